# Google Benchmark programs for the inner loops.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE mcvr_core mcvr_warnings benchmark::benchmark)
target_compile_definitions(bench_render PRIVATE MCVR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Set-coded chunks: decode and decode + render speed, and `bench_chunks --table`
# for bytes per sample against 16-bit positions, varints and the entropy bound.
set(MCVR_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder with the shared test volumes (*.nhdr + *.raw.gz)")
add_executable(bench_chunks bench_chunks.cpp)
target_link_libraries(bench_chunks PRIVATE mcvr_core mcvr_warnings benchmark::benchmark)
target_compile_definitions(bench_chunks PRIVATE
  MCVR_SHARED_DATA="${MCVR_SHARED_DATA}" MCVR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The table's varint+zstd column, when libzstd is found (Debian: libzstd-dev).
if(ZSTD_FOUND)
  target_link_libraries(bench_chunks PRIVATE PkgConfig::ZSTD)
  target_compile_definitions(bench_chunks PRIVATE MCVR_HAVE_ZSTD)
else()
  message(STATUS "bench_chunks: no libzstd found, its table leaves out varint+zstd")
endif()

# Shaded rendering against the bare shaded loop, and shaded preprocessing
# (the normal pass) of the embedded engine CT.
add_executable(bench_shading bench_shading.cpp)
target_link_libraries(bench_shading PRIVATE mcvr_core mcvr_warnings benchmark::benchmark)
target_compile_definitions(bench_shading PRIVATE MCVR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Preprocessing speed of the three samplers on the embedded engine CT.
add_executable(bench_preprocess bench_preprocess.cpp)
target_link_libraries(bench_preprocess PRIVATE mcvr_core mcvr_warnings benchmark::benchmark)
target_compile_definitions(bench_preprocess PRIVATE MCVR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A slow link on loopback (token bucket + latency) for the stream benchmarks
# and the tests that measure bandwidth adaptation.
add_library(mcvr_throttle STATIC throttle_proxy.cpp)
target_include_directories(mcvr_throttle PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mcvr_throttle PUBLIC Boost::headers Threads::Threads PRIVATE mcvr_warnings)
add_executable(throttle-proxy throttle_proxy_main.cpp)
target_link_libraries(throttle-proxy PRIVATE mcvr_throttle mcvr_core mcvr_warnings)

# The large-volume benchmark's phantom (bench/large_volume.py): writes a ball
# phantom of any size slab by slab and its exact image.
add_executable(mcvr-phantom phantom_main.cpp)
target_link_libraries(mcvr-phantom PRIVATE mcvr_cli mcvr_image_io mcvr_warnings)

# Bytes on the wire to a measured error (the exact reference) for a residual
# cloud and the plain one, streamed by an in-process server on loopback.
add_executable(bench_residual_bytes residual_bytes.cpp)
target_link_libraries(bench_residual_bytes PRIVATE mcvr_client mcvr_app mcvr_cli mcvr_warnings)
