# Volume files: NRRD, NIfTI-1, MetaImage, DICOM series and raw, read as
# slab sources (streamed, inflated, or mapped into memory), their patient
# axes, and the names a volume is known by.
target_sources(mcvr_core PRIVATE
  byte_stream.cpp
  data_layout.cpp
  dicom_series.cpp
  dicom_volume.cpp
  header_fields.cpp
  inflate_stream.cpp
  mapped_volume.cpp
  metaimage_reader.cpp
  nifti_reader.cpp
  nrrd_reader.cpp
  open_volume.cpp
  patient_axes.cpp
  raw_reader.cpp
  sample_decoder.cpp
  segment_stream.cpp
  stream_volume.cpp
  volume_name.cpp)
