# Google Benchmark programs for the inner loops.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE mcvr_core mcvr_warnings benchmark::benchmark)
