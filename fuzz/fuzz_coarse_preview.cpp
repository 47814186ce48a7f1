// Fuzz target: a preview frame's section (core/cloud/coarse_preview.h) as
// a stream client decodes it. The first byte picks the residual factor;
// the rest is the section, whose CRC the target writes (when it is long
// enough to hold one where its length says) so that the fuzzer reaches the
// spacing, length and inflate checks behind it.

#include <cstdint>
#include <span>
#include <vector>

#include "core/cloud/cloud_format.h"
#include "core/cloud/coarse_preview.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "fuzz/fuzz_clouds.h"

namespace {

using namespace mcvr;

CloudHeader residualHeader(uint8_t choice) {
    CloudHeader h = fuzz::fuzzHeader(0);
    h.volume.dims = {40, 33, 21};
    h.formatVersion = 3;
    h.residual = ResidualFields{};
    h.residual->factor = 2 << (choice % 3);
    h.residual->densityMass = 1.0;
    return h;
}

void fixCrc(std::vector<uint8_t>& section) {
    if (section.size() < kMinPreviewSectionBytes) return;
    const uint64_t packed = loadLE32(section.data() + 8);
    if (packed + kMinPreviewSectionBytes != section.size()) return;
    storeLE32(section.data() + 12 + packed, crc32c(std::span(section).subspan(4, 8 + packed)));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const CloudHeader header = residualHeader(data[0]);
    std::vector<uint8_t> section(data + 1, data + size);
    fixCrc(section);
    try {
        (void)decodePreviewSection(section, header, "the fuzz preview");
    } catch (const Error&) {
    }
    return 0;
}
