target_sources(mcvr_core PRIVATE
  volume_info.cpp
  slab_source.cpp
  byte_stream.cpp
  data_layout.cpp
  header_fields.cpp
  inflate_stream.cpp
  metaimage_reader.cpp
  nrrd_reader.cpp
  open_volume.cpp
  raw_reader.cpp
  sample_decoder.cpp
  segment_stream.cpp
  slab_walk.cpp
  stream_volume.cpp
  volume_hash.cpp
  volume_name.cpp
  volume_stats.cpp)
