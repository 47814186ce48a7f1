#pragma once
// Encoding and decoding of one chunk of a point cloud (layout in
// cloud_format.h). The same bytes are stored in a file and sent in a stream
// frame, so the server never re-encodes and the client decodes with this.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/cloud/position_grid.h"

namespace mcvr {

/// Bytes per sample of a plain payload, and of a decoded chunk: the
/// position and every attribute.
size_t sampleBytes(const CloudHeader& header);
/// Payload bytes of a plain chunk of `count` samples.
size_t chunkPayloadBytes(const CloudHeader& header, uint32_t count);
/// Framed bytes of a plain chunk of `count` samples (magic to CRC).
size_t chunkBytes(const CloudHeader& header, uint32_t count);
/// The most payload bytes a chunk of `count` samples may have: what
/// readers check a chunk's length against before allocating for it.
size_t maxChunkPayloadBytes(const CloudHeader& header, uint32_t count);

/// The framed chunk holding samples [firstSample, firstSample + count) of
/// `cloud`, whose encoding and attributes must be those of `header`.
/// Throws ArgumentError for a range outside the cloud, more than
/// header.chunkSamples samples or a cloud of another layout.
std::vector<uint8_t> encodeChunk(const CloudHeader& header, const PointCloud& cloud,
                                 uint64_t firstSample, uint32_t count);

/// The samples of one chunk, as decoded into host byte order: generation
/// order for plain chunks, curve order for set-coded ones (shuffleChunk
/// gives those the order a prefix needs).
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
/// the magic, count <= header.chunkSamples and a payload length that the
/// count allows (equal to chunkPayloadBytes for plain chunks, within the
/// set-coded bounds otherwise). Readers call it before allocating for the rest.
/// Throws CloudError naming the chunk index and what is wrong.
ChunkPrefix decodeChunkPrefix(const CloudHeader& header, std::span<const uint8_t> bytes,
                              uint64_t chunkIndex);

/// Decodes one whole framed chunk: `bytes` must be exactly its bytes. Checks
/// the prefix (as above) before allocating, the size, the CRC and, for
/// float32, that positions are finite; set-coded chunks also that every
/// position is in the grid and the stream ends at its length. Throws
/// CloudError naming the chunk index and what is wrong.
DecodedChunk decodeChunk(const CloudHeader& header, std::span<const uint8_t> bytes,
                         uint64_t chunkIndex);

/// The framed bytes of one chunk (magic to CRC) and its index in its cloud.
struct ChunkBytes {
    std::span<const uint8_t> bytes;
    uint64_t index = 0;
};

/// Decodes the chunks of one cloud, keeping what they share (the cell grid
/// of set coding) so that a stream of chunks pays for it once.
class ChunkDecoder {
  public:
    /// Throws CloudError when a set-coded header's precision cannot be used.
    explicit ChunkDecoder(const CloudHeader& header);

    const CloudHeader& header() const { return header_; }
    /// As decodeChunk, into `out`, whose storage is reused.
    void decode(std::span<const uint8_t> bytes, uint64_t chunkIndex, DecodedChunk& out) const;

    /// Checks the chunk as decode() does, then hands its positions to
    /// `visit`, the positions decode() gives in the same order, in blocks of
    /// at most kPositionBatch samples for set-coded chunks (which are thus
    /// never stored whole) and in one block for plain ones. Throws
    /// CloudError as decode() does; a set-coded chunk found bad only at the
    /// end of its stream throws after some blocks were visited.
    void visitPositions(std::span<const uint8_t> bytes, uint64_t chunkIndex,
                        const std::function<void(const PositionBlock&)>& visit) const;

    /// Samples per block visitPositions hands out from a set-coded chunk: a
    /// few kilobytes, which stay in the first-level cache.
    static constexpr uint32_t kPositionBatch = 512;

  private:
    std::span<const uint8_t> checkedPayload(std::span<const uint8_t> bytes, uint64_t chunkIndex,
                                            ChunkPrefix& prefix) const;
    void visitSetPositions(std::span<const uint8_t> payload, uint32_t count, uint64_t chunkIndex,
                           const std::function<void(const PositionBlock&)>& visit) const;

    CloudHeader header_;
    std::optional<PositionGrid> grid_;
};

/// Puts a uniformly random `count` of the chunk's samples first, in random
/// order, by the documented forward Fisher-Yates of cloud_format.h (seeded
/// by the cloud's seed and the chunk's first sample index): the same
/// samples for every reader, and an unbiased prefix. `count` = chunk.count
/// shuffles the whole chunk. Throws ArgumentError for count > chunk.count.
void shuffleChunk(const CloudHeader& header, uint64_t chunkIndex, DecodedChunk& chunk,
                  uint32_t count);

}  // namespace mcvr
