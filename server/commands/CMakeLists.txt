# mcvr_commands: the subcommands of mcvr-server, each thin: parse its
# options, call a library, print.
add_library(mcvr_commands STATIC
  bench_command.cpp
  info_command.cpp
  preprocess_command.cpp
  render_command.cpp
  render_serve_options.cpp
  serve_command.cpp
  residual_render.cpp
  weighted_render.cpp)
target_link_libraries(mcvr_commands PUBLIC mcvr_core mcvr_cli mcvr_image_io mcvr_eval
  PRIVATE mcvr_warnings mcvr_app ZLIB::ZLIB)
