# The stability suite: each test measures what a method does where methods
# fail (too few samples, zoom, close perspective, degenerate volumes,
# accumulation limits, poor baseline settings) and asserts a bound, an
# error message or a warning. `ctest -L stability` runs exactly these.
mcvr_add_test(test_stability
  SOURCES
    stability_support.cpp
    too_few_samples_test.cpp
    zoom_test.cpp
    perspective_test.cpp
    degenerate_volumes_test.cpp
    accumulation_limits_test.cpp
    baseline_settings_test.cpp
    scene_budget_test.cpp
    residual_cases_test.cpp
  LABELS stability)
# The same cases through the offline commands, on real files.
mcvr_add_test(test_stability_commands
  SOURCES
    stability_support.cpp
    stability_commands_test.cpp
  LABELS stability
  LIBS mcvr_commands mcvr_image_io ZLIB::ZLIB)
