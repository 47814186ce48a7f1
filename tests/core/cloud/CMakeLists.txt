mcvr_add_test(test_cloud
  SOURCES test_crc32c.cpp test_cloud_header.cpp test_point_cloud.cpp test_chunk_codec.cpp
          test_cloud_io.cpp test_save_cloud.cpp test_chunk_schedule.cpp test_gap_coder.cpp
          test_position_grid.cpp test_set_chunk.cpp test_set_cloud_io.cpp
          test_residual_cloud_io.cpp test_coarse_section.cpp
          test_coarse_preview.cpp test_hostile_clouds.cpp
  LABELS core cloud)
mcvr_add_test(test_set_accuracy SOURCES test_set_accuracy.cpp LABELS core cloud accuracy)
