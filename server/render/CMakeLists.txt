# mcvr_render: images for thin clients: the render service with its queue
# and caches, progressive images (multipart and WebSocket) and IIIF.
add_library(mcvr_render STATIC
  build_waits.cpp
  iiif_route.cpp
  image_cache.cpp
  image_cross_origin.cpp
  loaded_clouds.cpp
  progressive_image.cpp
  progressive_producer.cpp
  progressive_session.cpp
  render_metrics.cpp
  render_params.cpp
  render_queue.cpp
  render_route.cpp
  render_service.cpp
  render_socket_session.cpp)
target_link_libraries(mcvr_render PUBLIC mcvr_stream mcvr_cache mcvr_catalogue mcvr_net mcvr_protocol
  PRIVATE mcvr_warnings mcvr_image_io)
