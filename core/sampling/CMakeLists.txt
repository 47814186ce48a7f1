target_sources(mcvr_core PRIVATE bit_reversal.cpp chunk_shuffle.cpp kernel.cpp radical_inverse.cpp preprocess.cpp cumulative_sampler.cpp conditional_sampler.cpp conditional_x8.cpp monte_carlo_x8.cpp)
