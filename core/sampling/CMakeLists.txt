target_sources(mcvr_core PRIVATE kernel.cpp)
