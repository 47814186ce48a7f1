// Fuzz target: one chunk of a cloud (core/cloud/chunk_codec.h), decoded as a
// reader and a stream client decode it. The first byte picks the header
// (fuzz_clouds.h; low four bits) and the chunk's index (high four bits); the
// rest is the chunk from its magic to its payload, and the target appends
// the CRC, so that what is fuzzed is the decoder behind the CRC check.

#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/point_cloud.h"
#include "core/util/error.h"
#include "fuzz/fuzz_clouds.h"

namespace {

void decodeAll(const mcvr::CloudHeader& header, std::span<const uint8_t> bytes, uint64_t index) {
    const mcvr::ChunkDecoder decoder(header);
    mcvr::DecodedChunk chunk;
    decoder.decode(bytes, index, chunk);
    uint64_t visited = 0;
    decoder.visitPositions(bytes, index,
                           [&](const mcvr::PositionBlock& block) { visited += block.count; });
    if (visited != chunk.count) std::abort();
    mcvr::shuffleChunk(header, index, chunk, chunk.count);
    mcvr::CloudHeader empty = header;
    empty.sampleCount = 0;
    mcvr::PointCloud cloud(empty);
    mcvr::appendChunk(cloud, chunk, chunk.count);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const mcvr::CloudHeader header = mcvr::fuzz::fuzzHeader(data[0] & 15);
    const uint64_t index = data[0] >> 4;
    const std::vector<uint8_t> bytes = mcvr::fuzz::withChunkCrc({data + 1, size - 1});
    try {
        decodeAll(header, bytes, index);
    } catch (const mcvr::Error&) {
    }
    return 0;
}
