# mcvr_core: volumes, kernels, samplers, the point-cloud format, renderers,
# reference integrators and error measures. No networking.
add_library(mcvr_core STATIC)
target_include_directories(mcvr_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mcvr_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE mcvr_warnings ZLIB::ZLIB gdcmMSFF)

# Image files through OpenImageIO, apart from the core: OpenImageIO pulls in
# some 260 shared libraries, which every process that links it pays for at
# start-up; programs that write no image files stay free of it. The Film's
# files are here too (render/film_files.cpp); the rest of it is in the core.
add_library(mcvr_image_io STATIC render/film_files.cpp image/image_io.cpp
  image/progressive_frames.cpp)
target_link_libraries(mcvr_image_io PUBLIC mcvr_core PRIVATE mcvr_warnings PkgConfig::OpenImageIO)

add_subdirectory(util)
add_subdirectory(volume)
add_subdirectory(volume_io)
add_subdirectory(sampling)
add_subdirectory(cloud)
add_subdirectory(render)
add_subdirectory(image)
add_subdirectory(reference)
add_subdirectory(shading)
