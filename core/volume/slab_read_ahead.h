#pragma once
// A pass over a volume whose next slab is read and decoded on a thread of
// its own while the caller works on the current one: reading a file (from
// the disk or the page cache) and turning its samples into floats then
// overlaps the sums, hashes and tables made of the slab before it.

#include <cstdint>
#include <future>
#include <span>

#include "core/util/uninitialized.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// Consecutive slabs of `slices` z-slices of a source, from where it stands
/// to its end; sources that hold their samples (InMemoryVolume) hand them
/// out in place, with no thread. Holds two slabs (and, for a source whose
/// values differ from its densities, their values too).
class SlabReadAhead {
  public:
    SlabReadAhead(SlabSource& source, int64_t slices);
    /// Waits for the read in flight; its error, if any, is dropped.
    ~SlabReadAhead();
    SlabReadAhead(const SlabReadAhead&) = delete;
    SlabReadAhead& operator=(const SlabReadAhead&) = delete;

    /// The next slab (fewer slices at the end, empty once the source is
    /// exhausted), valid until the next call. Rethrows what reading it threw
    /// (VolumeError naming the file for truncated or corrupt data).
    std::span<const float> next();

    /// What SlabSource::valuesBehind gives for the slab next() gave last.
    std::span<const float> valuesBehind() const { return behind_; }

  private:
    struct Slab {
        UninitializedVector<float> densities, values;
        std::span<const float> given, behind;
    };

    void readInto(Slab& slab);
    void startNext();

    SlabSource& source_;
    int64_t slices_;
    bool inPlace_ = false, started_ = false;
    Slab slabs_[2];
    int current_ = 0;
    std::future<void> pending_;
    std::span<const float> behind_;
};

}  // namespace mcvr
