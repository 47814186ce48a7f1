# MCVR_FUZZ=ON: every target is built with libFuzzer's coverage
# instrumentation, AddressSanitizer and UBSan, so that the libraries the fuzz
# targets call are instrumented too; fuzz/ then links its libFuzzer programs.
if(MCVR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MCVR_FUZZ needs clang (libFuzzer): configure with "
      "-DCMAKE_CXX_COMPILER=clang++ in a build folder of its own")
  endif()
  # The sources silence some of GCC's warnings by name, which clang does not know.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()
