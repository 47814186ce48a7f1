# mcvr_net: the HTTP/1.1 transport of the server (Boost.Beast): listener,
# sessions (plain or TLS, through OpenSSL), router, request targets and
# queries, byte ranges, file bodies, limits and timeouts, and the one takeover
# through which every WebSocket and streaming route gets its connection; in
# policy/, who may ask: allowed hosts and origins, CORS, the proxy's
# Forwarded fields and each client's share. It knows no feature of the server.
add_library(mcvr_net STATIC
  byte_range.cpp
  file_range_body.cpp
  http_message.cpp
  http_metrics.cpp
  http_session.cpp
  json_error.cpp
  listener.cpp
  metrics_text.cpp
  request_target.cpp
  router.cpp
  server_log.cpp
  session_registry.cpp
  tls_context.cpp
  transfer_coding.cpp
  websocket_key.cpp
  policy/client_shares.cpp
  policy/cors_policy.cpp
  policy/forwarded.cpp
  policy/host_policy.cpp)
target_link_libraries(mcvr_net PUBLIC mcvr_core mcvr_protocol Boost::headers Threads::Threads
  nlohmann_json::nlohmann_json OpenSSL::SSL OpenSSL::Crypto PRIVATE mcvr_warnings)
