// Fuzz target: a NIfTI-1 or NIfTI-2 file (core/volume_io/nifti_reader.h), its
// header and the samples after it. An input that starts with gzip's magic
// is read as a .nii.gz, any other as a .nii.

#include <cstdint>

#include "core/volume_io/nifti_reader.h"
#include "fuzz/fuzz_volume_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const bool gzip = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
    mcvr::fuzz::readVolumeFile(data, size, gzip ? "volume.nii.gz" : "volume.nii",
                               mcvr::readNiftiLayout);
    return 0;
}
