# Shading, depth cueing and surface enhancement: gradients, normal encoding,
# lights, the normal attribute pass and the shaded reference integrator.
target_sources(mcvr_core PRIVATE
  depth_cue.cpp
  display_brightness.cpp
  gradient_magnitude_volume.cpp
  grid_gradient.cpp
  lambert_shading.cpp
  normal_encoding.cpp
  normal_pass.cpp
  render_mode.cpp
  scene_file.cpp
  shaded_axis_reference.cpp
  shading_scene.cpp
  shading_table.cpp
  slice_window.cpp
  surface_enhancement.cpp
  weighted_image.cpp)
