mcvr_add_test(test_protocol
  SOURCES test_version.cpp test_client_messages.cpp test_server_messages.cpp
          test_chunk_frame.cpp test_wire_bytes.cpp test_mutation.cpp
          test_density_query.cpp
          test_residual_protocol.cpp
  LABELS protocol
  LIBS mcvr_protocol)
