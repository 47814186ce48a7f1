#include "core/shading/slice_window.h"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <string>

#include "core/util/error.h"

namespace mcvr {

SliceWindow::SliceWindow(SlabSource& source)
    : source_(source), sliceVoxels_(source.info().sliceVoxels()), depth_(source.info().dims[2]) {}

void SliceWindow::cover(int64_t lo, int64_t hi) {
    lo = std::clamp<int64_t>(lo, 0, depth_);
    hi = std::clamp<int64_t>(hi, lo, depth_);
    assert(lo >= first_);
    // Slices nobody asked for are still read (and shown to onRead) so that
    // every pass sees the whole volume in order; a window-sized step at a time.
    while (nextRead_ < lo) {
        dropBelow(nextRead_);
        readUpTo(std::min(lo, nextRead_ + std::max<int64_t>(hi - lo, 1)));
    }
    dropBelow(lo);
    readUpTo(hi);
}

const float* SliceWindow::slice(int64_t k) const {
    if (k < 0 || k >= depth_) return nullptr;
    assert(k >= first_ && k < first_ + count_);
    return buffer_.data() + (k - first_) * sliceVoxels_;
}

void SliceWindow::rewind() {
    source_.rewind();
    first_ = count_ = nextRead_ = 0;
}

void SliceWindow::dropBelow(int64_t lo) {
    const int64_t drop = std::min(lo - first_, count_);
    if (drop <= 0) return;
    float* data = buffer_.data();
    std::memmove(data, data + drop * sliceVoxels_,
                 static_cast<size_t>((count_ - drop) * sliceVoxels_) * sizeof(float));
    first_ += drop;
    count_ -= drop;
}

void SliceWindow::readUpTo(int64_t end) {
    const size_t needed = static_cast<size_t>((end - first_) * sliceVoxels_);
    if (buffer_.size() < needed) buffer_.resize(needed);
    while (nextRead_ < end) {
        const auto out = std::span<float>(buffer_).subspan(
            static_cast<size_t>(count_ * sliceVoxels_),
            static_cast<size_t>((end - nextRead_) * sliceVoxels_));
        const int64_t got = source_.read(end - nextRead_, out);
        if (got <= 0)
            throw VolumeError(source_.info().path + ": the data ended after " +
                              std::to_string(nextRead_) + " of " + std::to_string(depth_) +
                              " slices");
        count_ += got;
        nextRead_ += got;
        if (onRead) onRead(out.first(static_cast<size_t>(got * sliceVoxels_)));
    }
}

}  // namespace mcvr
