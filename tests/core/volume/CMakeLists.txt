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
    test_slab_read_ahead.cpp
    test_volume_hash.cpp
    test_volume_stats.cpp
  LABELS core volume
  LIBS ZLIB::ZLIB)

# The DICOM series reader and patient axes, with series written by GDCM.
mcvr_add_test(test_dicom
  SOURCES
    test_dicom_series.cpp
    test_patient_axes.cpp
  LABELS core volume
  LIBS ZLIB::ZLIB gdcmMSFF)
