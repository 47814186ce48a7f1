cmake_minimum_required(VERSION 3.25)
project(mcvr VERSION 0.1.0 LANGUAGES CXX
  DESCRIPTION "Monte Carlo volume rendering with progressive point-cloud streaming")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MCVR_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(MCVR_BUILD_TESTS "Build the test suite" ON)
option(MCVR_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MCVR_FUZZ "Build the libFuzzer programs of fuzz/ (clang; ASan and UBSan everywhere)" OFF)

include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)
include(cmake/Fuzzing.cmake)
include(cmake/Dependencies.cmake)

add_subdirectory(core)
add_subdirectory(protocol)
add_subdirectory(cli)
add_subdirectory(eval)
add_subdirectory(server)
add_subdirectory(client)

if(MCVR_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(MCVR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MCVR_BUILD_TESTS OR MCVR_FUZZ)
  add_subdirectory(fuzz)
endif()
