# Exact and numerical reference integrators.
target_sources(mcvr_core PRIVATE axis_projection.cpp ball_phantom.cpp gauss_legendre.cpp)
target_sources(mcvr_core PRIVATE
  camera_rays.cpp
  numerical_image.cpp
  pixel_loop.cpp
  ray_integral.cpp
  reconstructed_density.cpp)
target_sources(mcvr_core PRIVATE ray_caster.cpp siddon_projector.cpp)
target_sources(mcvr_core PRIVATE fourier_projector.cpp)
# Fourier volume rendering: FFTW, and its threads library for the 3-D transform.
target_link_libraries(mcvr_core PRIVATE PkgConfig::FFTW fftw3_threads)
target_sources(mcvr_core PRIVATE reference_image.cpp)
