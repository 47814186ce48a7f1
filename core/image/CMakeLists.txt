# Images once rendered: pixel formats, quantization (Eq. 15) and the error
# measures; their files (image_io, progressive_frames) are in mcvr_image_io.
target_sources(mcvr_core PRIVATE
  image_format.cpp
  image_metrics.cpp
  image_quantization.cpp)
