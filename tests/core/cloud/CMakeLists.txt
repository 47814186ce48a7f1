mcvr_add_test(test_cloud
  SOURCES test_crc32c.cpp test_cloud_header.cpp test_point_cloud.cpp test_chunk_codec.cpp
          test_cloud_io.cpp test_save_cloud.cpp
  LABELS core cloud)
