# mcvr_app: the assembled server: every room's routes on one router, the
# status routes and the web viewer's files, started and stopped together.
add_library(mcvr_app STATIC
  http_server.cpp
  server_metrics.cpp
  status_routes.cpp
  web_assets.cpp)
target_link_libraries(mcvr_app PUBLIC mcvr_render mcvr_stream mcvr_cache mcvr_catalogue mcvr_net
  PRIVATE mcvr_warnings)
