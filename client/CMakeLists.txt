# mcvr_client: the native client (stream session over a Beast WebSocket,
# progressive view, the view command); mcvr-client only dispatches.
add_library(mcvr_client STATIC
  progressive_view.cpp
  stream_connection.cpp
  stream_url.cpp
  view_command.cpp
  view_session.cpp)
target_link_libraries(mcvr_client
  PUBLIC mcvr_core mcvr_protocol mcvr_cli mcvr_image_io Boost::headers Threads::Threads
  PRIVATE mcvr_warnings)
target_compile_definitions(mcvr_client PRIVATE MCVR_VERSION_STRING="${PROJECT_VERSION}")

add_executable(mcvr-client main.cpp)
target_link_libraries(mcvr-client PRIVATE mcvr_client mcvr_warnings)
