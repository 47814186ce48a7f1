# The installed tree (`cmake --install` of this build into a temporary
# prefix) and the evaluation charts drawn by an mcvr-server that runs
# outside the build tree.
mcvr_add_test(test_install
  SOURCES installed_tree_test.cpp chart_scripts_test.cpp
  LABELS install
  LIBS Boost::headers ZLIB::ZLIB)
add_dependencies(test_install mcvr-server mcvr-client)
target_compile_definitions(test_install PRIVATE
  MCVR_SERVER_EXE="$<TARGET_FILE:mcvr-server>"
  MCVR_CMAKE_COMMAND="${CMAKE_COMMAND}"
  MCVR_BUILD_DIR="${PROJECT_BINARY_DIR}")
