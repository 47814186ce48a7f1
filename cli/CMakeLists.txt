# mcvr_cli: the command-line options the executables share (volume, sampling,
# view, brightness), so that mcvr-server and mcvr-client spell and document
# them the same way.
add_library(mcvr_cli STATIC command_options.cpp cloud_layout_options.cpp shading_options.cpp)
target_link_libraries(mcvr_cli PUBLIC mcvr_core PRIVATE mcvr_warnings)
