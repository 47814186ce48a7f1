# tests for client/ and the server's WebSocket stream: a real server on
# loopback, the real client library, the offline accumulation as reference.
mcvr_add_test(test_client
  SOURCES
    test_stream.cpp
    test_client_units.cpp
  LABELS client:server
  LIBS mcvr_client mcvr_http)

# The executable: help, exit codes, files written.
mcvr_add_test(test_client_command
  SOURCES test_client_command.cpp
  LABELS client:server
  LIBS mcvr_http)
add_dependencies(test_client_command mcvr-client)
target_compile_definitions(test_client_command PRIVATE MCVR_CLIENT_EXE="$<TARGET_FILE:mcvr-client>")
