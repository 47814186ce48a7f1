# Camera, accumulator, quantization and error estimate, image output.
target_sources(mcvr_core PRIVATE
  accumulator.cpp
  band_splats.cpp
  bare_loop.cpp
  camera.cpp
  image_metrics.cpp
  image_quantization.cpp
  pixel_indices.cpp
  pixel_map.cpp
  sample_weights.cpp
  scatter_anchors.cpp
  view_budget.cpp)
target_sources(mcvr_core PRIVATE weighted_accumulator.cpp)
