# mcvr_stream: the WebSocket cloud stream (protocol/README.md) and the rate
# control that sizes its frames.
add_library(mcvr_stream STATIC
  rate_control.cpp
  stream_metrics.cpp
  stream_route.cpp
  stream_session.cpp)
target_link_libraries(mcvr_stream PUBLIC mcvr_cache mcvr_catalogue mcvr_net mcvr_protocol
  PRIVATE mcvr_warnings)
target_compile_definitions(mcvr_stream PRIVATE MCVR_VERSION_STRING="${PROJECT_VERSION}")
