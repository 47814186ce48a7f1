#pragma once
// Files that once crashed or exhausted the readers, kept as fixtures: the
// volume headers of tests/fixtures/hostile (each says in a comment what it
// does) and clouds whose bytes are made here, since a nesting 100,000 levels
// deep is easier to write as a loop than to read as a file.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/cloud/cloud_format.h"
#include "core/util/crc32c.h"

namespace mcvr::test {

inline std::filesystem::path hostileFixtures() {
    return std::filesystem::path(MCVR_SOURCE_DIR) / "tests" / "fixtures" / "hostile";
}

/// The hostile volume headers of the fixtures folder.
inline std::vector<std::string> hostileVolumeNames() {
    return {"pattern_int64_min.nhdr", "pattern_overflow.nhdr", "huge_slice.nhdr",
            "huge_volume.nhdr",       "byte_skip_max.nrrd",    "gzip_byte_skip_max.nhdr",
            "pattern_int64_min.mhd"};
}

/// An .mcpc file whose header is `json`, under a correct CRC, and no chunks.
inline std::string cloudFileWithHeader(const std::string& json, uint32_t version = 2) {
    std::string file(kCloudMagic);
    file.resize(kFileHeaderPrefixBytes + json.size() + kCrcBytes);
    auto* bytes = reinterpret_cast<uint8_t*>(file.data());
    storeLE32(bytes + 8, version);
    storeLE32(bytes + 12, uint32_t(json.size()));
    file.replace(kFileHeaderPrefixBytes, json.size(), json);
    const auto* text = reinterpret_cast<const uint8_t*>(json.data());
    storeLE32(bytes + kFileHeaderPrefixBytes + json.size(), crc32c({text, json.size()}));
    return file;
}

/// `depth` arrays nested in one another: "[[[...]]]".
inline std::string nestedArrays(int depth) {
    return std::string(size_t(depth), '[') + std::string(size_t(depth), ']');
}

/// Copies the fixtures folder's files into `folder` (created if need be).
inline void copyHostileFixtures(const std::filesystem::path& folder) {
    std::filesystem::create_directories(folder);
    for (const auto& entry : std::filesystem::directory_iterator(hostileFixtures()))
        std::filesystem::copy_file(entry.path(), folder / entry.path().filename(),
                                   std::filesystem::copy_options::overwrite_existing);
}

}  // namespace mcvr::test
