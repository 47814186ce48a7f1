# tests for the server rooms: a real server on loopback driven by a real HTTP
# client; the executable's own test starts `mcvr-server serve` and signals it.
mcvr_add_test(test_server
  SOURCES
    test_http_units.cpp
    test_http_routes.cpp
    test_cloud_cache.cpp
    test_cache_budget.cpp
    test_volume_memory.cpp
    test_catalogue_listing.cpp
    test_http_robustness.cpp
    test_client_shares.cpp
    test_host_policy.cpp
    test_web_assets.cpp
    test_worker_count.cpp
    test_preprocess_command.cpp
    test_render_command.cpp
    test_hostile_requests.cpp
    test_hostile_data.cpp
  LABELS server
  LIBS mcvr_app gdcmMSFF)
add_dependencies(test_server mcvr-server)
target_compile_definitions(test_server PRIVATE MCVR_SERVER_EXE="$<TARGET_FILE:mcvr-server>")

# nginx (Debian package) as a caching reverse proxy in front of the server.
mcvr_add_test(test_nginx_cache
  SOURCES test_nginx_cache.cpp
  LABELS server nginx
  LIBS mcvr_app)

# The benchmarks' slow link, against the real server.
if(TARGET mcvr_throttle)
  mcvr_add_test(test_throttle_proxy
    SOURCES test_throttle_proxy.cpp
    LABELS server bench
    LIBS mcvr_app mcvr_throttle)
endif()

# 200 abusive connections beside a normal client (measures throughput: alone),
# and a flood of half-sent requests and idle WebSockets from a few addresses
# beside a normal client (prints its latencies).
mcvr_add_test(test_load_faults
  SOURCES test_load_faults.cpp test_connection_flood.cpp
  LABELS server load
  LIBS mcvr_app
  SERIAL)

# Server-side rendering (the render route) against the offline renderer.
mcvr_add_test(test_render_route
  SOURCES test_render_route.cpp test_render_units.cpp test_iiif_route.cpp
    test_density_routes.cpp
    test_progressive_stream.cpp test_cross_origin.cpp test_residual_render.cpp
  LABELS server
  LIBS mcvr_app mcvr_image_io)
add_dependencies(test_render_route mcvr-server)
target_compile_definitions(test_render_route PRIVATE MCVR_SERVER_EXE="$<TARGET_FILE:mcvr-server>")

# The cloud stream's session in memory: its protocol machine with a clock
# the tests move, a scripted cache, a real cloud file and injected faults;
# its Beast adapter over Beast's test stream, failing at every step.
mcvr_add_test(test_stream_session
  SOURCES test_stream_machine.cpp test_stream_machine_faults.cpp test_stream_session.cpp
    test_residual_stream.cpp
  LABELS server
  LIBS mcvr_stream)

# `mcvr-server bench` run as a program, beside stand-in anchors.
mcvr_add_test(test_bench_command
  SOURCES test_bench_command.cpp
  LABELS server bench)
add_dependencies(test_bench_command mcvr-server)
target_compile_definitions(test_bench_command PRIVATE MCVR_SERVER_EXE="$<TARGET_FILE:mcvr-server>")

# Signed, expiring, revocable URLs of guarded volumes: the ticket codec, and
# the cloud and image routes with tickets on a real server.
mcvr_add_test(test_tickets
  SOURCES tickets/test_url_tickets.cpp tickets/test_ticket_routes.cpp
  LABELS server
  LIBS mcvr_app)

# The shares of the clients a trusted proxy reports (serve --trust-proxy).
mcvr_add_test(test_forwarded_shares
  SOURCES replicas/test_forwarded_shares.cpp
  LABELS server
  LIBS mcvr_app)

# Three `serve` processes over one shared cache behind nginx, as
# docker/compose.yaml lays them out; one is killed while it streams.
if(TARGET mcvr_throttle)
  mcvr_add_test(test_replicas
    SOURCES replicas/test_replicas.cpp
    LABELS server nginx
    LIBS mcvr_app mcvr_image_io mcvr_throttle)
  add_dependencies(test_replicas mcvr-server mcvr-client)
  target_compile_definitions(test_replicas PRIVATE MCVR_SERVER_EXE="$<TARGET_FILE:mcvr-server>"
    MCVR_CLIENT_EXE="$<TARGET_FILE:mcvr-client>")
endif()
