# mcvr_eval: the evaluation commands (`mcvr-server eval`, `eval-bytes`):
# every method's speed against its accuracy, and accuracy against the bytes a
# viewer receives, with the plastimatch peer and the chart scripts.
add_library(mcvr_eval STATIC
  eval_command.cpp
  bytes_eval_command.cpp
  chart_script.cpp
  plastimatch_peer.cpp)
target_link_libraries(mcvr_eval PUBLIC mcvr_core mcvr_cli PRIVATE mcvr_warnings mcvr_image_io)
