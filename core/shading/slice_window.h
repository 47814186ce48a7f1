#pragma once
// A sliding window over the z-slices of a SlabSource, read front to back.
// Passes that look at a slice's neighbours (central differences, kernel
// taps) hold only the few slices around the ones they work on; slices
// outside the volume read as absent, i.e. zero density.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "core/volume/slab_source.h"

namespace mcvr {

class SliceWindow {
  public:
    /// A window over `source`, which must outlive it and start at slice 0.
    explicit SliceWindow(SlabSource& source);

    /// Makes slices [lo, hi) (clipped to the volume) available: drops those
    /// below lo and reads forward up to hi. lo must not decrease between
    /// calls until rewind(). Throws VolumeError when the source ends early.
    void cover(int64_t lo, int64_t hi);

    /// Slice k's nx * ny samples, x fastest; nullptr for k outside the
    /// volume. Otherwise k must lie in the range of the last cover().
    const float* slice(int64_t k) const;

    /// Rewinds the source and empties the window.
    void rewind();

    /// Slices read from the source so far in this pass.
    int64_t slicesRead() const { return nextRead_; }

    /// Called with every run of slices just read, in order, each slice once
    /// per pass (content hashing); slicesRead() already counts the run.
    std::function<void(std::span<const float> samples)> onRead;

  private:
    void dropBelow(int64_t lo);
    void readUpTo(int64_t end);

    SlabSource& source_;
    int64_t sliceVoxels_;
    int64_t depth_;
    std::vector<float> buffer_;
    int64_t first_ = 0;     // slice held at the start of buffer_
    int64_t count_ = 0;     // slices held
    int64_t nextRead_ = 0;  // always first_ + count_
};

}  // namespace mcvr
