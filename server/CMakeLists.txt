# mcvr-server: the offline commands (preprocess, render, info, bench) and,
# later, the streaming server. The library holds the commands; main dispatches.
add_library(mcvr_server_lib STATIC
  offline/preprocess_command.cpp
  offline/render_command.cpp
  offline/info_command.cpp
  offline/bench_command.cpp
  offline/eval_command.cpp
  offline/bytes_eval_command.cpp
  offline/chart_script.cpp
  offline/plastimatch_peer.cpp)
target_link_libraries(mcvr_server_lib PUBLIC mcvr_core mcvr_cli mcvr_image_io PRIVATE mcvr_warnings ZLIB::ZLIB)

add_executable(mcvr-server main.cpp)
target_link_libraries(mcvr-server PRIVATE mcvr_server_lib mcvr_warnings)

# `serve`: the HTTP server in server/http.
add_subdirectory(http)
target_sources(mcvr_server_lib PRIVATE offline/serve_command.cpp offline/render_serve_options.cpp)
target_link_libraries(mcvr_server_lib PRIVATE mcvr_http)

# Shaded, depth-cued and surface-enhanced rendering options (render, preprocess).
target_sources(mcvr_server_lib PRIVATE offline/shading_options.cpp offline/weighted_render.cpp)

# Cloud format and chunk layout options of preprocess (set-coded chunks).
target_sources(mcvr_server_lib PRIVATE offline/cloud_layout_options.cpp)

# The web viewer (server/web), plain files: copied next to the executable so
# that `serve` finds them in the build tree, installed to share/mcvr/web.
set(MCVR_WEB_FILES web/index.html web/viewer.js web/viewer.css)
set(mcvr_web_copies)
foreach(file ${MCVR_WEB_FILES})
  get_filename_component(name ${file} NAME)
  set(copy ${CMAKE_CURRENT_BINARY_DIR}/web/${name})
  add_custom_command(OUTPUT ${copy}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${copy}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file}
    COMMENT "Copying the web viewer's ${name}")
  list(APPEND mcvr_web_copies ${copy})
endforeach()
add_custom_target(mcvr_web_viewer ALL DEPENDS ${mcvr_web_copies})
add_dependencies(mcvr-server mcvr_web_viewer)
install(TARGETS mcvr-server RUNTIME DESTINATION bin)
install(FILES ${MCVR_WEB_FILES} DESTINATION share/mcvr/web)
