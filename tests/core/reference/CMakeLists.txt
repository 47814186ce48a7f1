# tests for core/reference
mcvr_add_test(test_reference
  SOURCES
    axis_projection_test.cpp
    monte_carlo_versus_exact_test.cpp
  LABELS core reference)
