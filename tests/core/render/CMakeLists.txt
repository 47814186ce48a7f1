# tests for core/render. The image-file tests link OpenImageIO, whose start-up
# cost every test process would otherwise pay, so they get an executable of
# their own.
mcvr_add_test(test_render
  SOURCES
    accumulator_test.cpp
    accumulator_chunks_test.cpp
    camera_test.cpp
    image_metrics_test.cpp
    image_quantization_test.cpp
    pixel_indices_test.cpp
    pixel_map_test.cpp
    scatter_anchors_test.cpp
  LABELS core render)
mcvr_add_test(test_image_io
  SOURCES image_io_test.cpp
  LABELS core render
  LIBS mcvr_image_io)
mcvr_add_test(test_film
  SOURCES film_test.cpp
  LABELS core render
  LIBS mcvr_image_io)
mcvr_add_test(test_residual_film
  SOURCES residual_film_test.cpp
  LABELS core render)
mcvr_add_test(test_coarse_projection
  SOURCES coarse_projection_test.cpp
  LABELS core render accuracy)
mcvr_add_test(test_lattice_resampling
  SOURCES lattice_resampling_test.cpp
  LABELS core render)
