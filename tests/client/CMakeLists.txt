# tests for client/ and the server's WebSocket stream: a real server on
# loopback, the real client library, the offline accumulation as reference.
mcvr_add_test(test_client
  SOURCES
    test_stream.cpp
    test_stream_load.cpp
    test_residual_view.cpp
    test_client_units.cpp
    test_orbit_view.cpp
    test_tls.cpp
  LABELS client:server
  LIBS mcvr_client mcvr_app)

# The executable: help, exit codes, files written.
mcvr_add_test(test_client_command
  SOURCES test_client_command.cpp
  LABELS client:server
  LIBS mcvr_app mcvr_image_io)
add_dependencies(test_client_command mcvr-client mcvr-server)
target_compile_definitions(test_client_command PRIVATE
  MCVR_CLIENT_EXE="$<TARGET_FILE:mcvr-client>" MCVR_SERVER_EXE="$<TARGET_FILE:mcvr-server>")

# --window under Xvfb: a screenshot of the window against final.png, and
# after a real pointer drag (xdotool) against the offline render there.
mcvr_add_test(test_client_window
  SOURCES test_client_window.cpp
  LABELS client:server
  LIBS mcvr_client mcvr_app mcvr_image_io)
add_dependencies(test_client_window mcvr-client)
target_compile_definitions(test_client_window PRIVATE MCVR_CLIENT_EXE="$<TARGET_FILE:mcvr-client>")
# The drag needs a slow link, so that it happens while the stream runs.
if(TARGET mcvr_throttle)
  target_link_libraries(test_client_window PRIVATE mcvr_throttle)
  target_compile_definitions(test_client_window PRIVATE MCVR_HAVE_THROTTLE)
endif()
