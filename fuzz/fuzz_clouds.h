#pragma once
// The cloud headers the chunk and frame targets decode against: one of each
// chunk layout (plain and set coding, unorm16 and float32 positions, with
// and without attributes), chosen by an input's first byte, so that a fuzzer
// reaches every decoder without having to forge a header's content hash.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/set_chunk.h"
#include "core/util/crc32c.h"

namespace mcvr::fuzz {

inline CloudHeader fuzzHeader(uint8_t choice) {
    CloudHeader h;
    h.volume.dims = {9, 7, 5};
    h.volume.spacing = {1.0, 0.5, 2.0};
    h.volume.type = ScalarType::UInt8;
    h.volume.name = "fuzz";
    h.volumeHash = "00112233445566778899aabbccddeeff";
    h.seed = 42;
    h.sampleCount = 1000;
    h.totalMass = 1.0;
    h.positions = choice & 1 ? PositionEncoding::Float32 : PositionEncoding::UNorm16;
    h.frame = PositionFrame::forSupport(h.volume, h.kernel);
    if (choice & 2) h.attributes = {"normal_oct16", "gradmag_f16"};
    h.chunkSamples = 64;
    h.chunkSchedule = {8, 16, 32};
    h.formatVersion = 2;
    if (choice & 4) useSetCoding(h, choice & 8 ? 0.5 : 0.25);
    return h;
}

/// The headers fuzzHeader gives, one per distinct choice.
inline constexpr uint8_t kFuzzHeaders = 16;

/// `bytes` as a framed chunk: a CRC-32C of bytes [4, size) appended, so that
/// the decoder goes past its CRC check.
inline std::vector<uint8_t> withChunkCrc(std::span<const uint8_t> bytes) {
    std::vector<uint8_t> chunk(bytes.begin(), bytes.end());
    const uint32_t crc = chunk.size() >= 4 ? crc32c(std::span(chunk).subspan(4)) : 0;
    chunk.resize(chunk.size() + kCrcBytes);
    storeLE32(chunk.data() + chunk.size() - kCrcBytes, crc);
    return chunk;
}

}  // namespace mcvr::fuzz
