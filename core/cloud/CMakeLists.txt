target_sources(mcvr_core PRIVATE point_cloud.cpp)
