target_sources(mcvr_core PRIVATE
  chunk_codec.cpp
  chunk_file.cpp
  chunk_schedule.cpp
  cloud_header.cpp residual_fields.cpp coarse_section.cpp coarse_preview.cpp
  cloud_reader.cpp
  cloud_writer.cpp
  gap_coder.cpp
  image_target.cpp
  point_cloud.cpp
  position_grid.cpp
  sample_attribute.cpp
  set_chunk.cpp)
