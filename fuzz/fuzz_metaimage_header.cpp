// Fuzz target: a MetaImage file (core/volume_io/metaimage_reader.h), its header
// and, for ElementDataFile = LOCAL, its samples (raw or zlib).

#include <cstdint>

#include "core/util/error.h"
#include "core/volume_io/metaimage_reader.h"
#include "fuzz/fuzz_volume_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    mcvr::fuzz::readVolumeFile(data, size, "volume.mha", mcvr::parseMetaImageHeader);
    return 0;
}
