#include "core/volume/slab_read_ahead.h"

#include <algorithm>

namespace mcvr {

SlabReadAhead::SlabReadAhead(SlabSource& source, int64_t slices)
    : source_(source), slices_(std::max<int64_t>(slices, 1)) {}

SlabReadAhead::~SlabReadAhead() {
    if (pending_.valid()) pending_.wait();
}

void SlabReadAhead::readInto(Slab& slab) {
    if (slab.densities.size() < size_t(slices_ * source_.info().sliceVoxels()))
        resizeSlab(slab.densities, slices_, source_.info());
    const int64_t got = source_.read(slices_, slab.densities);
    slab.given =
        std::span<const float>(slab.densities).first(size_t(got * source_.info().sliceVoxels()));
    slab.behind = source_.valuesBehind(slab.given);
    // A mapping source keeps only its last slab's values, and the one after
    // this is read before the caller asks for these.
    if (slab.behind.data() != slab.given.data()) {
        slab.values.resize(slab.behind.size());
        std::copy(slab.behind.begin(), slab.behind.end(), slab.values.begin());
        slab.behind = std::span<const float>(slab.values).first(slab.behind.size());
    }
}

void SlabReadAhead::startNext() {
    Slab& slab = slabs_[current_ ^ 1];
    pending_ = std::async(std::launch::async, [this, &slab] { readInto(slab); });
}

std::span<const float> SlabReadAhead::next() {
    if (!started_) {
        started_ = true;
        if (const std::span<const float> held = source_.readInPlace(slices_); !held.empty()) {
            inPlace_ = true;
            behind_ = source_.valuesBehind(held);
            return held;
        }
        readInto(slabs_[current_]);
    } else if (inPlace_) {
        const std::span<const float> held = source_.readInPlace(slices_);
        behind_ = held.empty() ? held : source_.valuesBehind(held);
        return held;
    } else if (!pending_.valid()) {  // the last slab was the end
        behind_ = {};
        return {};
    } else {
        pending_.get();
        current_ ^= 1;
    }
    const Slab& slab = slabs_[current_];
    behind_ = slab.behind;
    if (!slab.given.empty()) startNext();
    return slab.given;
}

}  // namespace mcvr
