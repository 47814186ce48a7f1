#include "core/sampling/residual_source.h"

#include <algorithm>

#include "core/util/error.h"
#include "core/volume/slab_walk.h"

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

ResidualMasses measureResiduals(SlabSource& volume, const CoarseGrid& grid) {
    const int64_t n = volume.info().sliceVoxels();
    std::vector<float> predicted(static_cast<size_t>(n));
    ResidualMasses masses;
    forEachSlab(volume, [&](std::span<const float> slab, int64_t first) {
        for (int64_t s = 0; s < int64_t(slab.size()) / n; ++s) {
            predictSlice(grid, first + s, predicted);
            const float* p = slab.data() + s * n;
            for (int64_t v = 0; v < n; ++v) {
                const float d = p[v] - predicted[size_t(v)];
                masses.density += p[v];
                (d > 0.0f ? masses.positive : masses.negative) += std::abs(d);
            }
        }
    });
    return masses;
}

}  // namespace mcvr
