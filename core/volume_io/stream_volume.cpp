#include "core/volume_io/stream_volume.h"

#include <algorithm>
#include <cassert>

#include "core/util/error.h"
#include "core/volume_io/sample_decoder.h"
#include "core/volume_io/segment_stream.h"

namespace mcvr {
namespace {

// Bytes decoded at a time: large enough that the per-call cost of the
// stream vanishes, small enough to stay in cache. A multiple of 8, so that
// it always holds whole samples.
constexpr size_t kBufferBytes = size_t(1) << 18;

}  // namespace

StreamVolume::StreamVolume(const DataLayout& layout, NegativeSamples negatives)
    : StreamVolume(layout.info,
                   std::make_unique<SegmentStream>(layout.info.path, layout.encoding,
                                                   resolveSegments(layout)),
                   layout.bigEndian, negatives, layout.describedBy) {}

StreamVolume::StreamVolume(VolumeInfo info, std::unique_ptr<ByteStream> data, bool bigEndian,
                           NegativeSamples negatives, std::string describedBy)
    : info_(std::move(info)),
      describedBy_(std::move(describedBy)),
      data_(std::move(data)),
      swap_(needsByteSwap(bigEndian)),
      negatives_(negatives),
      buffer_(kBufferBytes) {
    checkGeometry(info_);
}

int64_t StreamVolume::read(int64_t slices, std::span<float> out) {
    const int64_t n = std::min(slices, info_.dims[2] - nextSlice_);
    if (n <= 0) return 0;
    const size_t count = static_cast<size_t>(n * info_.sliceVoxels());
    assert(out.size() >= count);
    const size_t sampleBytes = static_cast<size_t>(scalarBytes(info_.type));
    const int64_t firstVoxel = nextSlice_ * info_.sliceVoxels();
    for (size_t done = 0; done < count;) {
        const size_t want = std::min(count - done, buffer_.size() / sampleBytes);
        const auto bytes = std::span(buffer_).first(want * sampleBytes);
        const size_t got = data_->read(bytes);
        bytesRead_ += static_cast<int64_t>(got);
        if (got < bytes.size()) failTruncated();
        const auto samples = out.subspan(done, want);
        decodeSamples(bytes, info_.type, swap_, samples);
        if (!info_.rescale.isIdentity()) rescaleSamples(samples, info_.rescale);
        checkSamples(samples, info_, firstVoxel + static_cast<int64_t>(done), negatives_);
        done += want;
    }
    nextSlice_ += n;
    return n;
}

void StreamVolume::rewind() {
    data_->rewind();
    nextSlice_ = 0;
    bytesRead_ = 0;
}

void StreamVolume::failTruncated() const {
    const int64_t sliceBytes = info_.sliceVoxels() * scalarBytes(info_.type);
    throw VolumeError(info_.path + ": the data ends in slice " +
                      std::to_string(bytesRead_ / sliceBytes) + " of " +
                      std::to_string(info_.dims[2]) + ": " + describedBy_ + " says " +
                      describeLayout(info_) + " but the data holds only " +
                      std::to_string(bytesRead_) + " bytes (a truncated or incomplete file)");
}

}  // namespace mcvr
