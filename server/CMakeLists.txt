# mcvr-server: the offline commands (server/commands) and `serve`, the
# HTTP server assembled from the rooms below.

# The rooms, each a library that depends only on those listed before it
# (server/README.md draws them).
add_subdirectory(net)
add_subdirectory(catalogue)
add_subdirectory(cache)
add_subdirectory(stream)
add_subdirectory(render)
add_subdirectory(app)
add_subdirectory(commands)

add_executable(mcvr-server main.cpp)
target_link_libraries(mcvr-server PRIVATE mcvr_commands mcvr_warnings)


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
