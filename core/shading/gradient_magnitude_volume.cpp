#include "core/shading/gradient_magnitude_volume.h"

#include <algorithm>

#include "core/shading/grid_gradient.h"
#include "core/util/error.h"

namespace mcvr {

GradientMagnitudeVolume::GradientMagnitudeVolume(SlabSource& density)
    : info_(density.info()), window_(density), hasher_(VolumeHasher::forVolume(info_)) {
    window_.onRead = [this, &density](std::span<const float> samples) {
        hasher_.update(density.valuesBehind(samples));
        if (window_.slicesRead() == info_.dims[2]) densityHash_ = hasher_.hex();
    };
}

int64_t GradientMagnitudeVolume::read(int64_t slices, std::span<float> out) {
    const int64_t n = std::min(slices, info_.dims[2] - next_);
    if (n <= 0) return 0;
    const int64_t voxels = info_.sliceVoxels();
    if (int64_t(out.size()) < n * voxels)
        throw ArgumentError("gradient-magnitude read of " + std::to_string(n) + " slices needs " +
                            std::to_string(n * voxels) + " floats of output, got " +
                            std::to_string(out.size()));
    window_.cover(next_ - 1, next_ + n + 1);
    for (int64_t s = 0; s < n; ++s)
        gradientMagnitudeSlice(window_, info_, next_ + s, out.data() + s * voxels);
    next_ += n;
    return n;
}

void GradientMagnitudeVolume::rewind() {
    window_.rewind();
    hasher_ = VolumeHasher::forVolume(info_);
    next_ = 0;
}

}  // namespace mcvr
