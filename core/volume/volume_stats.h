#pragma once
// Summary statistics of a volume's samples: what the `info` command prints,
// and the check that refuses a volume with nothing to sample.

#include <cstdint>

#include "core/volume/slab_source.h"

namespace mcvr {

/// Range, sum and occupancy of all samples of a volume.
struct VolumeStats {
    float min = 0.0f;
    float max = 0.0f;
    double sum = 0.0;     ///< in double: exact for integer samples up to 2^53
    int64_t nonZero = 0;  ///< samples > 0
    int64_t count = 0;    ///< all samples

    double mean() const { return count > 0 ? sum / double(count) : 0.0; }
};

/// Reads every slice of `source` once (rewinding before and after); with
/// `values`, also the statistics of the values behind the densities
/// (SlabSource::valuesBehind), which differ for a mapped volume.
VolumeStats scanVolume(SlabSource& source, VolumeStats* values = nullptr);

/// Throws VolumeError "FILE: every sample is zero: there is nothing to
/// sample" when `stats` has no non-zero sample.
void requireNonZero(const VolumeStats& stats, const VolumeInfo& info);

}  // namespace mcvr
