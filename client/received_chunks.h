#pragma once
// The chunk bytes a client has received, kept as they came off the wire
// (set-coded: about 2 bytes a sample, 32.5 MB for engine's 16M-sample
// cloud for 256², against 100 MB of decoded 16-bit positions), so that
// the image of any other view can be drawn again from any whole-chunk
// prefix with Film::addChunks. The stream adds to it on its thread while a
// window draws from it on another: every member is safe to call from any
// thread, and the bytes of a chunk never move once added. A residual
// cloud's coarse grid is kept beside its chunks, for the coarse image of
// every view, and so is its preview, which a window shows until the grid
// is in.

#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_header.h"
#include "core/sampling/coarse_grid.h"
#include "protocol/protocol.h"

namespace mcvr::client {

class ReceivedChunks {
  public:
    /// The cloud the chunks are of; a resumed stream passes the same cloud again.
    void setCloud(const CloudHeader& header);
    std::optional<CloudHeader> cloud() const;
    /// A residual cloud's coarse grid; one sent again is the same and kept once.
    void setCoarse(const CoarseGrid& grid);
    /// The coarse grid, once it came (residual clouds only).
    std::optional<CoarseGrid> coarse() const;
    /// The coarse grid's preview (core/cloud/coarse_preview.h), sent before it.
    void setPreview(const CoarseGrid& preview);
    std::optional<CoarseGrid> preview() const;

    /// Keeps a copy of `chunks`, which continue the chunks held (a frame's
    /// chunks, checked by frameChunks). Throws ArgumentError for a gap.
    void add(std::span<const protocol::FrameChunk> chunks);

    /// Chunks held: the cloud's first count() chunks.
    size_t count() const;
    /// Samples in the first `chunks` chunks held.
    uint64_t samples(size_t chunks) const;
    /// The first `chunks` chunks whose samples come nearest `target`, at
    /// least one (when any is held) and at most count().
    size_t chunksNear(uint64_t target) const;
    /// Chunks [first, end) as addChunks takes them, valid while this lives.
    std::vector<ChunkBytes> range(size_t first, size_t end) const;

  private:
    mutable std::mutex mutex_;
    std::optional<CloudHeader> cloud_;
    std::optional<CoarseGrid> coarse_, preview_;
    std::deque<std::vector<uint8_t>> bytes_;  ///< one element a chunk; a deque never moves them
    std::vector<uint64_t> ends_;              ///< samples in chunks [0, i]
};

}  // namespace mcvr::client
