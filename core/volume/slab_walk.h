#pragma once
// One pass over a whole volume in bounded slabs, for the consumers that only
// look at each sample once (statistics, content hashing).

#include <cstdint>
#include <functional>
#include <span>

#include "core/volume/slab_source.h"

namespace mcvr {

/// Floats per slab a walk aims for (4 MiB); a slab is at least one slice.
inline constexpr int64_t kWalkSlabFloats = int64_t(1) << 20;

/// Rewinds `source`, then calls visit(samples, firstSlice) for consecutive
/// slabs until the last slice, and rewinds again so that the next reader
/// starts at slice 0. Throws VolumeError if the source ends early.
void forEachSlab(
    SlabSource& source,
    const std::function<void(std::span<const float> samples, int64_t firstSlice)>& visit);

}  // namespace mcvr
