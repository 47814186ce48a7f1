#include "server/stream/cloud_cursor.h"

#include <algorithm>
#include <sstream>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/coarse_preview.h"
#include "core/cloud/coarse_section.h"
#include "protocol/chunk_layout.h"
#include "protocol/protocol_error.h"

namespace mcvr::server {

using protocol::ErrorCode;
using protocol::ProtocolError;

CloudCursor::CloudCursor(std::unique_ptr<ChunkSource> chunks, const std::string& hash,
                         uint64_t firstSample)
    : chunks_(std::move(chunks)), id_(protocol::CloudId::fromHex(hash)) {
    const CloudHeader& h = header();
    if (firstSample > h.sampleCount)
        throw ProtocolError("first_sample " + std::to_string(firstSample) +
                                " is past the end of the cloud " + hash + ", which holds " +
                                std::to_string(h.sampleCount) +
                                " samples: resume from at most that many",
                            ErrorCode::BadRequest);
    if (!protocol::isChunkBoundary(h, firstSample))
        throw ProtocolError("first_sample " + std::to_string(firstSample) +
                                " is not a chunk boundary of cloud " + hash + " (" +
                                std::to_string(h.sampleCount) + " samples in chunks of " +
                                std::to_string(h.chunkSamples) + ")",
                            ErrorCode::BadRequest);
    next_ = chunkOfSample(h, firstSample);
    endAt(h.sampleCount);
}

uint64_t CloudCursor::nextSample() const {
    return firstSampleOfChunk(header(), next_);
}

uint64_t CloudCursor::endSample() const {
    return firstSampleOfChunk(header(), end_);
}

void CloudCursor::endAt(uint64_t budget) {
    const CloudHeader& h = header();
    budget = std::min(budget, h.sampleCount);
    const uint64_t end = budget == 0 ? 0 : chunkOfSample(h, budget - 1) + 1;
    end_ = std::max(end, next_);
}

// Rounding down would shorten every interval by up to a chunk's time, so
// the frame takes the count whose bytes come nearest the target.
uint64_t CloudCursor::frameChunks(uint64_t capBytes, double targetBytes) const {
    uint64_t n = 1;
    while (next_ + n < end_ && n < protocol::kMaxChunksPerFrame) {
        const double now = double(chunks_->bytes(next_, n));
        const double more = double(chunks_->bytes(next_, n + 1));
        if (more > double(capBytes) || more - targetBytes >= targetBytes - now) break;
        ++n;
    }
    return n;
}

OutgoingMessage CloudCursor::sectionFrame(protocol::FrameType type, uint64_t sequence,
                                          std::vector<uint8_t> section) const {
    protocol::FrameHeader fh;
    fh.type = type;
    fh.cloud = id_;
    fh.sequence = sequence;
    fh.layout = protocol::ChunkLayout::of(header());
    OutgoingMessage out;
    out.frame = true;
    out.payload = std::move(section);
    out.head = protocol::encodeFrameHeader(fh, out.payload);
    return out;
}

OutgoingMessage CloudCursor::takeCoarseFrame(uint64_t sequence, bool plainOnly) {
    std::vector<uint8_t> section = chunks_->readCoarseSection();
    if (plainOnly) section = recodeCoarseSection(header(), section, CoarseEncoding::Plain);
    return sectionFrame(protocol::FrameType::Coarse, sequence, std::move(section));
}

OutgoingMessage CloudCursor::takePreviewFrame(uint64_t sequence, PreviewCache* previews) {
    const auto make = [this] {
        const std::vector<uint8_t> section = chunks_->readCoarseSection();
        std::istringstream in(std::string(section.begin(), section.end()));
        const CoarseGrid grid = readCoarseSection(in, header(), "the coarse section of the cloud");
        return encodePreviewSection(header(), grid);
    };
    if (!previews) return sectionFrame(protocol::FrameType::Preview, sequence, make());
    return sectionFrame(protocol::FrameType::Preview, sequence,
                        *previews->get(header().contentHash(), make));
}

OutgoingMessage CloudCursor::takeFrame(uint64_t sequence, uint64_t count) {
    const CloudHeader& h = header();
    protocol::FrameHeader fh;
    fh.cloud = id_;
    fh.sequence = sequence;
    fh.firstChunk = next_;
    fh.firstSample = firstSampleOfChunk(h, next_);
    fh.sampleCount = uint32_t(firstSampleOfChunk(h, next_ + count) - fh.firstSample);
    fh.chunkCount = uint32_t(count);
    fh.layout = protocol::ChunkLayout::of(h);
    OutgoingMessage out;
    out.frame = true;
    out.payload = chunks_->read(next_, count);
    out.head = protocol::encodeFrameHeader(fh, out.payload);
    out.chunks = count;
    out.samples = fh.sampleCount;
    next_ += count;
    return out;
}

}  // namespace mcvr::server
