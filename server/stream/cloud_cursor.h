#pragma once
// Where one stream stands in its cloud: the chunks it reads from, the next
// chunk to send, and the chunk it ends before under the current stopping
// rule. It cuts the next frame in whole chunks and reads its bytes.

#include <cstdint>
#include <memory>
#include <string>

#include "protocol/cloud_id.h"
#include "server/stream/chunk_source.h"
#include "server/stream/preview_cache.h"
#include "server/stream/stream_action.h"

namespace mcvr::server {

class CloudCursor {
  public:
    /// At `firstSample` of the cloud `hash` that `chunks` holds, ending at
    /// its end. Throws ProtocolError (bad_request) when `firstSample` is no
    /// chunk boundary of it.
    CloudCursor(std::unique_ptr<ChunkSource> chunks, const std::string& hash, uint64_t firstSample);

    const CloudHeader& header() const { return chunks_->header(); }
    /// The first chunk not sent yet.
    uint64_t nextChunk() const { return next_; }
    /// The first sample not sent yet.
    uint64_t nextSample() const;
    /// One past the last sample the stream sends.
    uint64_t endSample() const;
    bool atEnd() const { return next_ >= end_; }

    /// Ends the stream at `budget` samples rounded up to a whole chunk,
    /// within the cloud, and never before what was already sent.
    void endAt(uint64_t budget);

    /// Framed bytes of the next chunk.
    uint64_t nextChunkBytes() const { return chunks_->bytes(next_, 1); }
    /// How many whole chunks from the next one the next frame carries:
    /// their bytes nearest `targetBytes` and at most `capBytes`, at least one.
    uint64_t frameChunks(uint64_t capBytes, double targetBytes) const;
    /// The frame of the next `count` chunks with sequence number
    /// `sequence`, read from the chunks; the cursor moves past them. Throws
    /// Error when the chunks cannot be read.
    OutgoingMessage takeFrame(uint64_t sequence, uint64_t count);
    /// The coarse frame of a residual cloud (protocol version 3), read from
    /// the chunks; the cursor stays. `plainOnly` (a version-3 peer) recodes
    /// a "CRS2" section as "CRSE". Throws Error when it cannot be read.
    OutgoingMessage takeCoarseFrame(uint64_t sequence, bool plainOnly);
    /// The preview frame of a residual cloud (protocol version 4): the
    /// preview of its coarse section (core/cloud/coarse_preview.h), from
    /// `previews` when given; the cursor stays. Throws Error when the
    /// section cannot be read.
    OutgoingMessage takePreviewFrame(uint64_t sequence, PreviewCache* previews = nullptr);

  private:
    OutgoingMessage sectionFrame(protocol::FrameType type, uint64_t sequence,
                                 std::vector<uint8_t> section) const;

    std::unique_ptr<ChunkSource> chunks_;
    protocol::CloudId id_;
    uint64_t next_ = 0, end_ = 0;  ///< chunk indices
};

}  // namespace mcvr::server
