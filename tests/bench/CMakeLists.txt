# The large-volume path (bench/large_volume.py) at 512^3: a ball phantom on
# disk, evicted from the page cache, served, streamed to the client, and the
# final image checked against its closed form and the server's memory bound;
# and at 256^3 as a signed float32 field that the client's density window
# maps back to the phantom's densities.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME large_volume_512
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/large_volume.py
      --build ${CMAKE_BINARY_DIR} --size 512 --work ${CMAKE_BINARY_DIR}/large-volume-test --check)
  set_tests_properties(large_volume_512 PROPERTIES LABELS "bench:large" RUN_SERIAL TRUE TIMEOUT 600)
  add_test(NAME large_field_float32_256
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/large_volume.py
      --build ${CMAKE_BINARY_DIR} --size 256 --type float32
      --work ${CMAKE_BINARY_DIR}/large-field-test --check)
  set_tests_properties(large_field_float32_256 PROPERTIES LABELS "bench:large" RUN_SERIAL TRUE
    TIMEOUT 600)
endif()
