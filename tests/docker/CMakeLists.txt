# docker/ without a Docker engine: the runtime stage of the Dockerfile
# installs a package for every library the executables load, runs as a user
# of its own and holds the install tree (with the web viewer); the compose
# file is valid to `docker compose config` (or Debian's docker-compose),
# skipped where neither is installed.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(docker_check ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docker_files_test.py)
  add_test(NAME docker_runtime_stage
    COMMAND ${docker_check} runtime ${PROJECT_SOURCE_DIR} $<TARGET_FILE:mcvr-server>
      $<TARGET_FILE:mcvr-client>)
  add_test(NAME docker_compose_config COMMAND ${docker_check} compose ${PROJECT_SOURCE_DIR})
  set_tests_properties(docker_runtime_stage docker_compose_config PROPERTIES
    LABELS docker SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
