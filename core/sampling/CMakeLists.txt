target_sources(mcvr_core PRIVATE chunk_shuffle.cpp kernel.cpp radical_inverse.cpp preprocess.cpp cumulative_sampler.cpp conditional_sampler.cpp)
