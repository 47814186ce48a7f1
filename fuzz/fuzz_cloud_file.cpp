// Fuzz target: a whole .mcpc file (core/cloud/cloud_reader.h): its header
// JSON and its chunks, read as `info` and `render` read them. When the input
// holds a whole file header, the target writes the header's CRC into it, so
// that what is fuzzed is the JSON behind the CRC check.

#include <cstdint>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"

namespace {

void fixHeaderCrc(std::string& file) {
    if (file.size() < mcvr::kFileHeaderPrefixBytes) return;
    auto* bytes = reinterpret_cast<uint8_t*>(file.data());
    const uint64_t json = mcvr::loadLE32(bytes + 12);
    if (mcvr::kFileHeaderPrefixBytes + json + mcvr::kCrcBytes > file.size()) return;
    const uint32_t crc = mcvr::crc32c({bytes + mcvr::kFileHeaderPrefixBytes, size_t(json)});
    mcvr::storeLE32(bytes + mcvr::kFileHeaderPrefixBytes + json, crc);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string file(reinterpret_cast<const char*>(data), size);
    fixHeaderCrc(file);
    std::istringstream in(file);
    try {
        mcvr::CloudReader reader(in, "fuzz.mcpc");
        (void)nlohmann::json(reader.header()).dump();
        const mcvr::PointCloud cloud = mcvr::readCloud(reader);
        (void)reader.warning();
    } catch (const mcvr::Error&) {
    }
    return 0;
}
