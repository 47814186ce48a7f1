mcvr_add_test(test_sampling
  SOURCES test_kernel.cpp test_radical_inverse.cpp test_kernel_inversion.cpp test_samplers.cpp
          test_bit_reversal.cpp test_sampler_paths.cpp test_coarse_grid.cpp test_residual_choice.cpp
          test_cdf_entries.cpp
  LABELS core sampling)
mcvr_add_test(test_large_volume SOURCES large_volume_test.cpp LABELS core sampling large)
