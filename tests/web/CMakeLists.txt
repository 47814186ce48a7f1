# The web viewer end to end in headless Debian chromium (playwright-core
# from npm, installed by `npm ci` into the build folder on first run). It
# skips, with the reason printed, where node, npm or chromium is missing.
add_test(NAME test_web_viewer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_viewer_test.sh ${CMAKE_CURRENT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR} $<TARGET_FILE:mcvr-server> ${PROJECT_SOURCE_DIR}/data)
# Alone, so that its timing (under a minute) does not depend on what else runs.
set_tests_properties(test_web_viewer PROPERTIES
  LABELS web SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
