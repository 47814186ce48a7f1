target_sources(mcvr_core PRIVATE
  chunk_codec.cpp
  cloud_header.cpp
  cloud_reader.cpp
  cloud_writer.cpp
  point_cloud.cpp
  sample_attribute.cpp)
