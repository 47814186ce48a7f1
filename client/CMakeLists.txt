# mcvr_client: the native client (stream session over a Beast WebSocket,
# progressive view, the view command); mcvr-client only dispatches.
add_library(mcvr_client STATIC
  orbit_view.cpp
  orbit_window.cpp
  progressive_view.cpp
  received_chunks.cpp
  stream_connection.cpp
  stream_url.cpp
  tls_verification.cpp
  view_command.cpp
  view_session.cpp)
target_link_libraries(mcvr_client
  PUBLIC mcvr_core mcvr_protocol mcvr_cli mcvr_image_io Boost::headers Threads::Threads
  OpenSSL::SSL OpenSSL::Crypto
  PRIVATE mcvr_warnings)
target_compile_definitions(mcvr_client PRIVATE MCVR_VERSION_STRING="${PROJECT_VERSION}")

# The --window display, in a library of its own: GLFW and OpenGL when they
# are found (Debian: libglfw3-dev, libgl-dev), otherwise a stand-in whose
# openImageWindow() says how to get them, so the client builds either way.
option(MCVR_WINDOW "mcvr-client --window through GLFW and OpenGL, when found" ON)
set(MCVR_HAVE_WINDOW OFF)
if(MCVR_WINDOW)
  find_package(glfw3 3.3 QUIET)
  set(OpenGL_GL_PREFERENCE GLVND)
  find_package(OpenGL QUIET)
  if(glfw3_FOUND AND OpenGL_FOUND)
    set(MCVR_HAVE_WINDOW ON)
  else()
    message(STATUS "mcvr-client: no GLFW or OpenGL found, building without --window")
  endif()
endif()
set(MCVR_HAVE_WINDOW ${MCVR_HAVE_WINDOW} PARENT_SCOPE)
if(MCVR_HAVE_WINDOW)
  add_library(mcvr_client_window STATIC image_window_glfw.cpp)
  target_link_libraries(mcvr_client_window PUBLIC mcvr_core PRIVATE mcvr_warnings glfw OpenGL::GL)
else()
  add_library(mcvr_client_window STATIC image_window_none.cpp)
  target_link_libraries(mcvr_client_window PUBLIC mcvr_core PRIVATE mcvr_warnings)
endif()
target_link_libraries(mcvr_client PUBLIC mcvr_client_window)

add_executable(mcvr-client main.cpp)
target_link_libraries(mcvr-client PRIVATE mcvr_client mcvr_warnings)
install(TARGETS mcvr-client RUNTIME DESTINATION bin)
