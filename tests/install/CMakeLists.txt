# The evaluation charts drawn by an mcvr-server that runs outside the build
# tree.
mcvr_add_test(test_install
  SOURCES chart_scripts_test.cpp
  LABELS install
  LIBS ZLIB::ZLIB)
add_dependencies(test_install mcvr-server)
target_compile_definitions(test_install PRIVATE MCVR_SERVER_EXE="$<TARGET_FILE:mcvr-server>")
