# tests for core/shading and core/render/weighted_accumulator
mcvr_add_test(test_shading
  SOURCES
    normal_encoding_test.cpp
    kernel_taps_test.cpp
    gradient_volume_test.cpp
    normal_pass_test.cpp
    shading_model_test.cpp
    sample_weights_test.cpp
    weighted_accumulator_test.cpp
    shaded_estimator_test.cpp
    surface_enhancement_test.cpp
  LABELS core shading)
# The offline commands' shading options, on real files in a temporary folder.
mcvr_add_test(test_shading_commands
  SOURCES shading_commands_test.cpp
  LABELS core shading
  LIBS mcvr_commands mcvr_image_io ZLIB::ZLIB)
