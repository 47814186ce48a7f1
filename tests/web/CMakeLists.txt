# The browser tests in headless Debian chromium (playwright-core from npm,
# installed by `npm ci` into the build folder on first run). Each skips,
# with the reason printed, where node, npm or chromium is missing.
set(MCVR_BROWSER_TEST ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.sh ${CMAKE_CURRENT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR})

# The web viewer end to end.
add_test(NAME test_web_viewer
  COMMAND ${MCVR_BROWSER_TEST} viewer_test.mjs $<TARGET_FILE:mcvr-server> ${PROJECT_SOURCE_DIR}/data)
# The viewer and a volume guarded by a bearer token.
add_test(NAME test_web_token
  COMMAND ${MCVR_BROWSER_TEST} token_test.mjs $<TARGET_FILE:mcvr-server> ${PROJECT_SOURCE_DIR}/data)
# A page of another site reading the image API (CORS).
add_test(NAME test_web_cors
  COMMAND ${MCVR_BROWSER_TEST} cors_test.mjs $<TARGET_FILE:mcvr-server>)
# Alone, so that their timing (under a minute) does not depend on what else runs.
set_tests_properties(test_web_viewer test_web_token test_web_cors PROPERTIES
  LABELS web SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
