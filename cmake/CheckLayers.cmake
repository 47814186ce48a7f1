# Fails when a source file includes a header of a part it may not depend on:
# every part of the tree may include only itself and the parts it builds on,
# so that the architecture the folders show stays true.
#   cmake -DSOURCE_DIR=<repository root> -P cmake/CheckLayers.cmake
#
# A part is a top-level folder, or a room of server/. The list says, for
# each part, the parts below it that it may include.
set(allowed
  "core:"
  "protocol:core"
  "cli:core"
  "eval:core cli"
  "server/net:core protocol"
  "server/catalogue:server/net core protocol"
  "server/cache:server/catalogue server/net core protocol"
  "server/stream:server/cache server/catalogue server/net core protocol"
  "server/render:server/stream server/cache server/catalogue server/net core protocol"
  "server/app:server/render server/stream server/cache server/catalogue server/net core protocol"
  "server/commands:server/app server/render server/stream server/cache server/catalogue server/net core protocol cli eval"
  "server:server/commands eval core"
  "client:core protocol cli")

if(NOT SOURCE_DIR)
  message(FATAL_ERROR "CheckLayers.cmake: pass -DSOURCE_DIR=<repository root>")
endif()

# The part a path (relative to the root) belongs to: the longest listed
# prefix, or empty for files outside every listed part.
function(part_of path out)
  set(best "")
  foreach(entry ${allowed})
    string(REGEX REPLACE ":.*" "" name "${entry}")
    string(LENGTH "${name}" n)
    string(LENGTH "${best}" b)
    if((path MATCHES "^${name}/") AND (n GREATER b))
      set(best "${name}")
    endif()
  endforeach()
  set(${out} "${best}" PARENT_SCOPE)
endfunction()

set(failures "")
foreach(entry ${allowed})
  string(REGEX REPLACE ":.*" "" part "${entry}")
  string(REGEX REPLACE "^[^:]*:" "" below "${entry}")
  separate_arguments(below)
  file(GLOB_RECURSE sources RELATIVE "${SOURCE_DIR}"
    "${SOURCE_DIR}/${part}/*.h" "${SOURCE_DIR}/${part}/*.cpp")
  foreach(source ${sources})
    part_of("${source}" owner)
    if(NOT owner STREQUAL part)
      continue()  # a deeper part's file, checked under that part
    endif()
    file(STRINGS "${SOURCE_DIR}/${source}" includes REGEX "^#include \"")
    foreach(line ${includes})
      string(REGEX REPLACE "^#include \"([^\"]*)\".*" "\\1" header "${line}")
      part_of("${header}" target)
      if(target STREQUAL "" OR target STREQUAL part)
        continue()
      endif()
      list(FIND below "${target}" found)
      if(found EQUAL -1)
        string(APPEND failures "  ${source} includes ${header}: ${part} may not depend on ${target}\n")
      endif()
    endforeach()
  endforeach()
endforeach()

if(failures)
  message(FATAL_ERROR "include edges that break the layering (cmake/CheckLayers.cmake):\n${failures}")
endif()
message(STATUS "every include follows the layering")
