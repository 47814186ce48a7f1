mcvr_add_test(test_sampling
  SOURCES test_kernel.cpp test_radical_inverse.cpp test_kernel_inversion.cpp test_samplers.cpp
  LABELS core sampling)
mcvr_add_test(test_large_volume SOURCES large_volume_test.cpp LABELS core sampling large)
