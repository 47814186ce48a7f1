# mcvr_stream: the WebSocket cloud stream (protocol/README.md): its protocol
# machine, the Beast adapter that runs it, and the rate control that sizes
# its frames.
add_library(mcvr_stream STATIC
  cache_clouds.cpp
  chunk_source.cpp
  cloud_cursor.cpp
  preview_cache.cpp
  progress_throttle.cpp
  rate_control.cpp
  send_queue.cpp
  stream_machine.cpp
  stream_metrics.cpp
  stream_route.cpp
  stream_session.cpp
  transport_failure.cpp)
target_link_libraries(mcvr_stream PUBLIC mcvr_cache mcvr_catalogue mcvr_net mcvr_protocol
  PRIVATE mcvr_warnings)
target_compile_definitions(mcvr_stream PRIVATE MCVR_VERSION_STRING="${PROJECT_VERSION}")
