# tests for core/reference
mcvr_add_test(test_reference
  SOURCES
    axis_projection_test.cpp
    ball_phantom_test.cpp
    monte_carlo_versus_exact_test.cpp
    numerical_image_test.cpp
    baselines_test.cpp
  LABELS core reference)
# The eval commands end to end (eval/).
mcvr_add_test(test_eval SOURCES eval_command_test.cpp LABELS reference LIBS mcvr_eval)
mcvr_add_test(test_bytes_eval SOURCES bytes_eval_test.cpp LABELS reference LIBS mcvr_eval)
