#pragma once
// Encoding and decoding of one chunk of a point cloud (layout in
// cloud_format.h). The same bytes are stored in a file and sent in a stream
// frame, so the server never re-encodes and the client decodes with this.

#include <cstdint>
#include <span>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"

namespace mcvr {

/// Payload bytes per sample: the position and every attribute.
size_t sampleBytes(const CloudHeader& header);
/// Payload bytes of a chunk of `count` samples.
size_t chunkPayloadBytes(const CloudHeader& header, uint32_t count);
/// Framed bytes of a chunk of `count` samples (magic to CRC).
size_t chunkBytes(const CloudHeader& header, uint32_t count);

/// Number of chunks of a whole cloud: ceil(sampleCount / chunkSamples).
uint64_t chunkCount(const CloudHeader& header);
/// Samples in chunk `chunkIndex` of a whole cloud (chunkSamples but the last).
uint32_t chunkSampleCount(const CloudHeader& header, uint64_t chunkIndex);

/// The framed chunk holding samples [firstSample, firstSample + count) of
/// `cloud`, whose encoding and attributes must be those of `header`.
/// Throws ArgumentError for a range outside the cloud, more than
/// header.chunkSamples samples or a cloud of another layout.
std::vector<uint8_t> encodeChunk(const CloudHeader& header, const PointCloud& cloud,
                                 uint64_t firstSample, uint32_t count);

/// The samples of one chunk, as decoded into host byte order.
struct DecodedChunk {
    uint32_t count = 0;
    PositionEncoding encoding = PositionEncoding::UNorm16;
    std::vector<uint16_t> unorm16;                 ///< 3 * count values when encoding is UNorm16
    std::vector<float> float32;                    ///< 3 * count values when encoding is Float32
    std::vector<std::vector<uint8_t>> attributes;  ///< per header attribute, count * bytes

    /// A view of the positions; valid while this chunk lives.
    PositionBlock positions() const;
};

/// The fixed-size start of a chunk, validated.
struct ChunkPrefix {
    uint32_t count = 0;
    uint32_t payloadBytes = 0;
};

/// Checks the first kChunkPrefixBytes of a chunk (`bytes` may hold more):
/// the magic, count <= header.chunkSamples and a payload length equal to
/// what the count implies. Readers call it before allocating for the rest.
/// Throws CloudError naming the chunk index and what is wrong.
ChunkPrefix decodeChunkPrefix(const CloudHeader& header, std::span<const uint8_t> bytes,
                              uint64_t chunkIndex);

/// Decodes one whole framed chunk: `bytes` must be exactly its bytes. Checks
/// the prefix (as above) before allocating, the size, the CRC and, for
/// float32, that positions are finite. Throws CloudError naming the chunk
/// index and what is wrong.
DecodedChunk decodeChunk(const CloudHeader& header, std::span<const uint8_t> bytes,
                         uint64_t chunkIndex);

}  // namespace mcvr
