# All dependencies come from Debian 12 packages (scripts/install-deps.sh).
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.81 REQUIRED CONFIG)
# DICOM series (libgdcm-dev): gdcmMSFF reads images and decodes their
# transfer syntaxes; GDCMConfig.cmake defines it and what it needs.
find_package(GDCM 3.0 REQUIRED CONFIG)
# TLS for the server and the client (libssl-dev).
find_package(OpenSSL REQUIRED)

# Debian 12's OpenImageIOConfig.cmake names /usr/include/opencv4, which is
# absent unless OpenCV is installed; its pkg-config file has no such problem.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Fourier volume rendering.
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)
# Optional: only bench_chunks uses zstd, as a yardstick for set-coded chunks.
pkg_check_modules(ZSTD IMPORTED_TARGET libzstd)

if(MCVR_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(MCVR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
