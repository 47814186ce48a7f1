# tests for client/ and the server's WebSocket stream: a real server on
# loopback, the real client library, the offline accumulation as reference.
mcvr_add_test(test_client
  SOURCES
    test_stream.cpp
    test_client_units.cpp
  LABELS client:server
  LIBS mcvr_client mcvr_http)
