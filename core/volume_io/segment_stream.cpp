#include "core/volume_io/segment_stream.h"

#include <algorithm>
#include <array>
#include <vector>

#include "core/util/error.h"
#include "core/volume_io/inflate_stream.h"

namespace mcvr {
namespace {

// Most decompressed bytes read past a segment's samples to size the excess.
constexpr int64_t kMaxDrainBytes = int64_t(1) << 28;

}  // namespace

SegmentStream::SegmentStream(std::string owner, DataEncoding encoding,
                             std::vector<ResolvedSegment> segments)
    : owner_(std::move(owner)), encoding_(encoding), segments_(std::move(segments)) {}

void SegmentStream::openSegment() {
    const ResolvedSegment& s = segments_[index_];
    const std::string file = s.file.string();
    auto raw = openFileStream(owner_, file, s.start);
    if (encoding_ == DataEncoding::Deflate) {
        const std::string name = file == owner_ ? owner_ : owner_ + " (data file " + file + ")";
        current_ = std::make_unique<InflateStream>(std::move(raw), name);
    } else {
        current_ = std::move(raw);
    }
    remaining_ = s.bytes;
    discard(s.decodedSkip);
}

void SegmentStream::discard(int64_t bytes) {
    std::array<std::byte, 4096> scratch;
    while (bytes > 0 && !ended_) {
        const size_t want = static_cast<size_t>(std::min<int64_t>(bytes, scratch.size()));
        const size_t got = current_->read(std::span(scratch).first(want));
        if (got < want) ended_ = true;
        bytes -= static_cast<int64_t>(got);
    }
}

// Compressed data are read to their end, even past the last sample: only
// there does zlib check the stream's CRC, which is what catches corruption
// that still decodes. Extra data are drained (up to a bound) so that the
// message can say how much there is, or that it is corrupt after all.
void SegmentStream::closeSegment() {
    if (encoding_ == DataEncoding::Deflate) {
        std::vector<std::byte> rest(size_t(1) << 16);
        int64_t extra = 0;
        for (size_t got; extra < kMaxDrainBytes && (got = current_->read(rest)) > 0;)
            extra += static_cast<int64_t>(got);
        if (extra > 0) {
            const ResolvedSegment& s = segments_[index_];
            const std::string total =
                extra < kMaxDrainBytes ? std::to_string(s.bytes + extra) + " bytes"
                                       : "more than " + std::to_string(s.bytes + extra) + " bytes";
            const std::string which =
                s.file.string() == owner_ ? "the data" : "data file " + s.file.string();
            throw VolumeError(owner_ + ": " + which + " decompresses to " + total +
                              ", more than the " + std::to_string(s.bytes) +
                              " bytes that the sizes and type give: size mismatch; check the "
                              "sizes and type");
        }
    }
    current_.reset();
    ++index_;
}

size_t SegmentStream::read(std::span<std::byte> out) {
    size_t done = 0;
    while (done < out.size() && !ended_ && index_ < segments_.size()) {
        if (!current_) {
            openSegment();
            if (ended_) break;
        }
        const size_t want = static_cast<size_t>(
            std::min<int64_t>(static_cast<int64_t>(out.size() - done), remaining_));
        const size_t got = current_->read(out.subspan(done, want));
        done += got;
        remaining_ -= static_cast<int64_t>(got);
        if (got < want) {
            ended_ = true;
        } else if (remaining_ == 0) {
            closeSegment();
        }
    }
    return done;
}

void SegmentStream::rewind() {
    current_.reset();
    index_ = 0;
    remaining_ = 0;
    ended_ = false;
}

}  // namespace mcvr
