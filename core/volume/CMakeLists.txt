target_sources(mcvr_core PRIVATE volume_info.cpp slab_source.cpp)
