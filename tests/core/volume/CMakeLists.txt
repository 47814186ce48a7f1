# tests for core/volume
mcvr_add_test(test_volume
  SOURCES
    test_density_mapping.cpp
    test_hostile_volumes.cpp
    test_inflate_stream.cpp
    test_mapped_volume.cpp
    test_metaimage_reader.cpp
    test_nifti_reader.cpp
    test_nrrd_reader.cpp
    test_raw_reader.cpp
    test_shared_volumes.cpp
    test_slab_interface.cpp
    test_volume_hash.cpp
    test_volume_stats.cpp
  LABELS core volume
  LIBS ZLIB::ZLIB)
