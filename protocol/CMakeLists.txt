# mcvr_protocol: the wire contract between the server and the client
# (version, JSON control messages, binary chunk frames, bounded decoders).
# Both ends link it and nothing else of each other.
add_library(mcvr_protocol STATIC
  chunk_frame.cpp
  chunk_layout.cpp
  client_messages.cpp
  cloud_id.cpp
  json_fields.cpp
  protocol_error.cpp
  server_messages.cpp
  stop_rule.cpp
  version.cpp)
target_link_libraries(mcvr_protocol
  PUBLIC mcvr_core nlohmann_json::nlohmann_json
  PRIVATE mcvr_warnings)
