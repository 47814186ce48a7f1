# mcvr_eval: the evaluation commands (`mcvr-server eval`, `eval-bytes`):
# every method's speed against its accuracy, and accuracy against the bytes a
# viewer receives, with the plastimatch peer and the chart scripts.
add_library(mcvr_eval STATIC
  eval_command.cpp
  bytes_eval_command.cpp
  chart_script.cpp
  plastimatch_peer.cpp)
target_link_libraries(mcvr_eval PUBLIC mcvr_core mcvr_cli PRIVATE mcvr_warnings mcvr_image_io)

# The chart scripts, installed to share/mcvr/bench. The commands look for
# them there (from the executable's bin/), then in the source tree the build
# was configured from, so that any build folder and any installed tree draws.
set(MCVR_CHART_SCRIPTS plot_eval.py plot_bytes.py plot_fig4.py plot_for_size.py)
list(TRANSFORM MCVR_CHART_SCRIPTS PREPEND ${PROJECT_SOURCE_DIR}/bench/)
set(MCVR_SCRIPTS_DESTINATION share/mcvr/bench)
install(PROGRAMS ${MCVR_CHART_SCRIPTS} DESTINATION ${MCVR_SCRIPTS_DESTINATION})
set_source_files_properties(chart_script.cpp PROPERTIES COMPILE_DEFINITIONS
  "MCVR_SCRIPTS_FROM_BIN=\"../${MCVR_SCRIPTS_DESTINATION}\";MCVR_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
