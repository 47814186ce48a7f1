# Build type "Asan": AddressSanitizer and UndefinedBehaviorSanitizer together,
# with enough optimisation that the statistical tests still finish in time.
# GCC 12 reports std::regex's std::function members as maybe uninitialized
# under the sanitizers' instrumentation (a false positive), which -Werror
# would make fatal; the warning stays on in every other build type.
set(CMAKE_CXX_FLAGS_ASAN
  "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined -Wno-maybe-uninitialized"
  CACHE STRING "Flags for the Asan build type" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_ASAN "-fsanitize=address,undefined"
  CACHE STRING "Linker flags for the Asan build type" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_ASAN "-fsanitize=address,undefined"
  CACHE STRING "Linker flags for the Asan build type" FORCE)
