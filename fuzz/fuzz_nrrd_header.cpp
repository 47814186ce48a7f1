// Fuzz target: a NRRD file (core/volume_io/nrrd_reader.h), its header and, for
// attached data, its samples (raw or gzip).

#include <cstdint>

#include "core/util/error.h"
#include "core/volume_io/nrrd_reader.h"
#include "fuzz/fuzz_volume_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    mcvr::fuzz::readVolumeFile(data, size, "volume.nrrd", mcvr::parseNrrdHeader);
    return 0;
}
