# mcvr_core: volumes, kernels, samplers, the point-cloud format, renderers,
# reference integrators and error measures. No networking.
add_library(mcvr_core STATIC)
target_include_directories(mcvr_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mcvr_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE mcvr_warnings ZLIB::ZLIB PkgConfig::OpenImageIO)

add_subdirectory(util)
add_subdirectory(volume)
add_subdirectory(sampling)
add_subdirectory(cloud)
add_subdirectory(render)
add_subdirectory(reference)
