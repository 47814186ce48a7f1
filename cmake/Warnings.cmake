# Warnings as an interface target: every project target links mcvr_warnings.
add_library(mcvr_warnings INTERFACE)
target_compile_options(mcvr_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion-null)
if(MCVR_WERROR)
  target_compile_options(mcvr_warnings INTERFACE -Werror)
endif()
