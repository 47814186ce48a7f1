# Fuzz targets: each fuzz_NAME.cpp defines LLVMFuzzerTestOneInput over one
# decoder of what comes from outside (requests, messages, frames, clouds,
# volume files). Every build links each with corpus_driver.cpp into
# fuzz_corpus_NAME, which ctest runs over the committed corpus/NAME, so that
# the inputs the fuzzers found stay regression tests under any compiler.
# With MCVR_FUZZ=ON (clang) each also becomes fuzz_NAME, a libFuzzer program
# built with AddressSanitizer and UBSan (docs/fuzzing.md).
set(MCVR_FUZZ_TARGETS
  request_target
  forwarded_headers
  cloud_query
  image_query
  iiif_request
  client_messages
  server_messages
  view_messages
  chunk_frame
  coarse_preview
  cloud_chunk
  cloud_file
  nrrd_header
  metaimage_header
  nifti_header)

set(fuzz_libs_request_target mcvr_net)
set(fuzz_libs_forwarded_headers mcvr_net)
set(fuzz_libs_cloud_query mcvr_net)
set(fuzz_libs_image_query mcvr_net)

foreach(name ${MCVR_FUZZ_TARGETS})
  set(libs mcvr_protocol ${fuzz_libs_${name}})
  add_executable(fuzz_corpus_${name} fuzz_${name}.cpp corpus_driver.cpp)
  target_link_libraries(fuzz_corpus_${name} PRIVATE ${libs} mcvr_warnings)
  if(MCVR_BUILD_TESTS)
    add_test(NAME fuzz_corpus_${name}
      COMMAND fuzz_corpus_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS fuzz)
  endif()
  if(MCVR_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${libs} mcvr_warnings)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
