# mcvr-server: the offline commands (preprocess, render, info, bench) and,
# later, the streaming server. The library holds the commands; main dispatches.
add_library(mcvr_server_lib STATIC)
target_link_libraries(mcvr_server_lib PUBLIC mcvr_core PRIVATE mcvr_warnings)
