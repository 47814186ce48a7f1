#include "core/volume/volume_stats.h"

#include <algorithm>

#include "core/util/error.h"
#include "core/volume/slab_walk.h"

namespace mcvr {

namespace {

void addSamples(VolumeStats& stats, std::span<const float> samples) {
    if (samples.empty()) return;
    if (stats.count == 0) stats.min = stats.max = samples[0];
    float lo = stats.min, hi = stats.max;
    double sum = 0.0;
    int64_t nonZero = 0;
    for (const float v : samples) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        sum += double(v);
        nonZero += v > 0.0f ? 1 : 0;
    }
    stats.min = lo;
    stats.max = hi;
    stats.sum += sum;
    stats.nonZero += nonZero;
    stats.count += static_cast<int64_t>(samples.size());
}

}  // namespace

VolumeStats scanVolume(SlabSource& source, VolumeStats* values) {
    VolumeStats stats;
    if (values) *values = VolumeStats{};
    forEachSlab(source, [&](std::span<const float> samples, int64_t) {
        addSamples(stats, samples);
        if (values) addSamples(*values, source.valuesBehind(samples));
    });
    return stats;
}

void requireNonZero(const VolumeStats& stats, const VolumeInfo& info) {
    if (stats.nonZero == 0)
        throw VolumeError(info.path + ": every sample is zero: there is nothing to sample");
}

}  // namespace mcvr
