include(GoogleTest)

# Where the shared CT volumes live; tests that need them skip with a printed
# reason when the folder is absent.
set(MCVR_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder with the shared test volumes (*.nhdr + *.raw.gz)")

# mcvr_add_test(NAME SOURCES... [LABELS l...] [LIBS lib...] [SERIAL])
# One GoogleTest executable per room; each test case becomes a ctest test.
# SERIAL: its cases run alone (they measure throughput).
function(mcvr_add_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE mcvr_core ${T_LIBS} mcvr_warnings GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MCVR_SHARED_DATA="${MCVR_SHARED_DATA}"
    MCVR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # gtest_discover_tests keeps only the first element of a list-valued
  # property, so the labels travel as one ":"-joined label; `ctest -L RE`
  # matches a regular expression, so `ctest -L stability` still selects.
  set(labels core)
  if(T_LABELS)
    set(labels ${T_LABELS})
  endif()
  list(JOIN labels ":" joined)
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)
  endif()
  # A case that hangs fails after five minutes rather than holding the
  # suite for ctest's default 25; none takes more than a minute.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${joined}" RUN_SERIAL ${serial} TIMEOUT 300)
endfunction()

add_subdirectory(core)
add_subdirectory(protocol)
add_subdirectory(server)
add_subdirectory(stability)
add_subdirectory(client)
add_subdirectory(web)
add_subdirectory(install)
add_subdirectory(docker)
add_subdirectory(bench)

# The folders' layering: no part includes a part above it (cmake/CheckLayers.cmake).
add_test(NAME layering
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layering PROPERTIES LABELS layout)
