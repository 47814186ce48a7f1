# mcvr_protocol: every wire contract between the server and its clients:
# the stream protocol (version, JSON control messages, binary chunk frames,
# bounded decoders), the cloud parameters every route and message names,
# the HTTP API's queries (cloud, render, IIIF), the render WebSocket's
# messages, and the API's error codes and error shape. Both ends link it and
# nothing else of each other.
add_library(mcvr_protocol STATIC
  api_error.cpp
  canonical_text.cpp
  chunk_frame.cpp
  chunk_layout.cpp
  client_messages.cpp
  cloud_id.cpp
  cloud_params.cpp
  cloud_query.cpp
  density_query.cpp
  iiif_request.cpp
  image_query.cpp
  json_fields.cpp
  parameter_error.cpp
  protocol_error.cpp
  server_messages.cpp
  stop_rule.cpp
  version.cpp
  view_messages.cpp)
target_link_libraries(mcvr_protocol
  PUBLIC mcvr_core nlohmann_json::nlohmann_json
  PRIVATE mcvr_warnings)
