# mcvr_http: the HTTP side of `mcvr-server serve` (Boost.Beast): listener,
# sessions, routes, the volume catalogue, the cloud cache and the WebSocket
# stream sessions.
add_library(mcvr_http STATIC
  api_routes.cpp
  byte_range.cpp
  chunk_file.cpp
  cloud_cache.cpp
  cloud_download.cpp
  cloud_params.cpp
  file_lock.cpp
  file_range_body.cpp
  file_stamp.cpp
  http_message.cpp
  http_server.cpp
  http_session.cpp
  job_queue.cpp
  json_error.cpp
  listener.cpp
  rate_control.cpp
  request_target.cpp
  router.cpp
  server_log.cpp
  server_metrics.cpp
  session_registry.cpp
  stream_session.cpp
  volume_catalogue.cpp
  volume_hash_cache.cpp)
target_link_libraries(mcvr_http PUBLIC mcvr_core mcvr_protocol Boost::headers Threads::Threads
  PRIVATE mcvr_warnings)

# Server-side rendering for thin clients: the render and IIIF routes, their
# parameters, queue and caches, per-volume tokens.
target_sources(mcvr_http PRIVATE
  iiif_request.cpp
  iiif_route.cpp
  image_cache.cpp
  loaded_clouds.cpp
  progressive_image.cpp
  progressive_producer.cpp
  progressive_session.cpp
  render_socket_session.cpp
  query_parameter.cpp
  render_params.cpp
  render_queue.cpp
  render_route.cpp
  render_service.cpp
  volume_lookup.cpp
  volume_tokens.cpp
  web_assets.cpp)
target_link_libraries(mcvr_http PRIVATE mcvr_image_io)
target_compile_definitions(mcvr_http PRIVATE MCVR_VERSION_STRING="${PROJECT_VERSION}")
