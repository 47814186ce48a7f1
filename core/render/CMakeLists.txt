# Camera, accumulators, the film that turns samples into images, the
# renderers of plain and residual clouds.
target_sources(mcvr_core PRIVATE
  accumulator.cpp
  band_splats.cpp
  bare_loop.cpp
  camera.cpp
  film.cpp
  coarse_projection.cpp
  face_projection.cpp
  residual_film.cpp
  lattice_resampling.cpp
  pixel_indices.cpp
  pixel_map.cpp
  sample_weights.cpp
  scatter_anchors.cpp
  view.cpp
  view_budget.cpp)
target_sources(mcvr_core PRIVATE weighted_accumulator.cpp)
