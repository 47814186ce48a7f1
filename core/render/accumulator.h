#pragma once
// Per-pixel sample counts of an X-ray image: what the offline renderer, the
// streaming client and the server all fill from position blocks, and the
// source of the normalized intensity I = M_uv / M and its error estimate.

#include <cstdint>
#include <span>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/render/camera.h"
#include "core/render/pixel_map.h"

namespace mcvr {

class PixelIndexer;

/// Progressive counts: add() takes any further block of samples, and the
/// result depends only on the multiset of samples added, never on how they
/// were split into blocks or over threads.
///
/// Counts are uint32 (a float counter stops counting at 2^24). They are exact
/// up to kMaxCount = 2^32 - 1 per pixel; a pixel that would exceed it stays at
/// kMaxCount and overflowed() turns true. No pixel can exceed the number of
/// samples added, so below 2^32 samples in total no check is needed at all.
class Accumulator {
  public:
    static constexpr uint32_t kMaxCount = 0xFFFFFFFFu;

    /// An empty image; throws ArgumentError for sides outside 1 .. kMaxImageSide.
    explicit Accumulator(ImageSize size);

    /// Restores saved state (a cache, a resumed session). Throws ArgumentError
    /// when counts does not hold W*H values or they sum to more than `total`.
    /// Pixels at kMaxCount count as overflowed.
    static Accumulator fromCounts(ImageSize size, std::vector<uint32_t> counts, uint64_t total);

    /// Projects every sample of `block` (positions of the cloud `header`
    /// describes) with `camera` and counts it in its pixel; every sample,
    /// inside the image or not, adds one to total(). Multithreaded for large
    /// blocks. Throws ArgumentError when the camera's image size differs or
    /// the block has no data for its encoding.
    void add(const CloudHeader& header, const PositionBlock& block, const Camera& camera);

    /// Adds every sample of the given chunks of the decoder's cloud, as
    /// decoding them and add()ing their positions would, count for count,
    /// but projecting set-coded positions in small batches as they are
    /// decoded, on every core (the chunks are split over the workers). On a
    /// CloudError (naming the chunk, as ChunkDecoder::decode) or a camera of
    /// another image size (ArgumentError) the image is left as it was.
    void addChunks(const ChunkDecoder& decoder, std::span<const ChunkBytes> chunks,
                   const Camera& camera);

    ImageSize size() const { return size_; }
    /// W*H counts, row 0 at the top, x fastest.
    std::span<const uint32_t> counts() const { return {counts_.data(), counts_.size() - 1}; }
    /// M: all samples added, including those outside the image.
    uint64_t total() const { return total_; }
    /// True once some pixel saturated at kMaxCount (its count is then a lower bound).
    bool overflowed() const { return overflowed_; }

    /// I = count / M per pixel (computed in double, stored as float); zeros
    /// while M = 0.
    std::vector<float> intensity() const;

    /// Back to an empty image of the same size.
    void reset();

  private:
    void addPiece(const CloudHeader& header, const PositionBlock& block, const Camera& camera);
    void addChunkGroup(const ChunkDecoder& decoder, std::span<const ChunkBytes> chunks,
                       const PixelIndexer& indexer);
    uint32_t* workerCounts(int worker, bool direct, int stride);
    void mergeWorkers(bool direct, int stride);
    void discardWorkers();

    ImageSize size_;
    // W*H counts and one more, where samples outside the image are counted
    // (PixelIndexer::outside()) and then ignored.
    std::vector<uint32_t> counts_;
    uint64_t total_ = 0;
    bool overflowed_ = false;
    // Per-worker count images (rows `stride` apart, padded for wide images
    // of set-coded chunks, and one slot more for the samples outside), kept
    // zero between calls so large adds need no allocation; in add() worker
    // 0 writes counts_ directly while no pixel can overflow.
    std::vector<std::vector<uint32_t>> scratch_;
    std::vector<char> used_;
};

}  // namespace mcvr
