target_sources(mcvr_core PRIVATE parallel.cpp)
