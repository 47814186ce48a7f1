# Volumes as the samplers see them: slabs of float densities, the density
# mappings (HU, windows, transfer functions), statistics and content hashes.
target_sources(mcvr_core PRIVATE
  density_choice.cpp
  density_mapping.cpp
  slab_read_ahead.cpp
  slab_source.cpp
  slab_walk.cpp
  volume_hash.cpp
  volume_info.cpp
  volume_stats.cpp)
