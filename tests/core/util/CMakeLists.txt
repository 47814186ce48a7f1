mcvr_add_test(test_util SOURCES test_huge_pages.cpp test_parallel.cpp test_radix_sort.cpp
  test_vector_state.cpp LABELS core util)
