# tests for core/render
mcvr_add_test(test_render
  SOURCES
    accumulator_test.cpp
    camera_test.cpp
    image_io_test.cpp
    image_metrics_test.cpp
    image_quantization_test.cpp
    pixel_map_test.cpp
  LABELS core render
  LIBS mcvr_image_io)
