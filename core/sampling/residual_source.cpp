#include "core/sampling/residual_source.h"

#include <algorithm>

#include "core/util/error.h"
#include "core/util/uninitialized.h"

namespace mcvr {

ResidualSource::ResidualSource(SlabSource& volume, const CoarseGrid& grid, int sign)
    : volume_(volume),
      grid_(grid),
      sign_(sign < 0 ? -1.0f : 1.0f),
      predicted_(size_t(volume.info().sliceVoxels())) {
    if (grid.fine != volume.info().dims)
        throw ArgumentError(volume.info().path + ": the coarse grid was fitted to another volume");
}

int64_t ResidualSource::read(int64_t slices, std::span<float> out) {
    const int64_t got = volume_.read(slices, out);
    const int64_t n = info().sliceVoxels();
    for (int64_t s = 0; s < got; ++s, ++nextSlice_) {
        predictSlice(grid_, nextSlice_, predicted_);
        float* p = out.data() + s * n;
        for (int64_t v = 0; v < n; ++v)
            p[v] = std::max(sign_ * (p[v] - predicted_[size_t(v)]), 0.0f);
    }
    return got;
}

void ResidualSource::rewind() {
    volume_.rewind();
    nextSlice_ = 0;
}

ResidualMasses measureResiduals(SlabSource& volume, const CoarseGrid& grid, size_t slabBytes) {
    const VolumeInfo& info = volume.info();
    const int64_t n = info.sliceVoxels();
    const int64_t depth = std::clamp<int64_t>(
        int64_t(slabBytes / sizeof(float)) / std::max<int64_t>(n, 1), 1, info.dims[2]);
    UninitializedVector<float> buffer;
    std::vector<float> predicted(static_cast<size_t>(n));
    ResidualMasses masses;
    volume.rewind();
    for (int64_t z = 0; z < info.dims[2];) {
        const std::span<const float> slab = readSlices(volume, depth, buffer);
        const int64_t got = int64_t(slab.size()) / n;
        if (got == 0)
            throw VolumeError(info.path + ": the data ended after " + std::to_string(z) + " of " +
                              std::to_string(info.dims[2]) + " slices");
        for (int64_t s = 0; s < got; ++s, ++z) {
            predictSlice(grid, z, predicted);
            const float* p = slab.data() + s * n;
            for (int64_t v = 0; v < n; ++v) {
                const float d = p[v] - predicted[size_t(v)];
                masses.density += p[v];
                (d > 0.0f ? masses.positive : masses.negative) += std::abs(d);
            }
        }
    }
    return masses;
}

}  // namespace mcvr
