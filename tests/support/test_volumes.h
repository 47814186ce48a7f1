#pragma once
// Small in-memory volumes for tests, built from a function of the voxel index.

#include <functional>
#include <memory>
#include <vector>

#include "core/volume/slab_source.h"

namespace mcvr::test {

inline std::unique_ptr<InMemoryVolume> makeVolume(
    int64_t nx, int64_t ny, int64_t nz, const std::function<float(int64_t, int64_t, int64_t)>& f,
    glm::dvec3 spacing = glm::dvec3(1.0)) {
    VolumeInfo info;
    info.dims = {nx, ny, nz};
    info.spacing = spacing;
    info.name = "test";
    info.path = "(test volume)";
    std::vector<float> v(size_t(nx * ny * nz));
    for (int64_t k = 0; k < nz; ++k)
        for (int64_t j = 0; j < ny; ++j)
            for (int64_t i = 0; i < nx; ++i) v[size_t((k * ny + j) * nx + i)] = f(i, j, k);
    return std::make_unique<InMemoryVolume>(info, std::move(v));
}

/// Integer-valued pseudo-random volume with some empty voxels and slices:
/// sums of its samples are exact in double precision.
inline std::unique_ptr<InMemoryVolume> makeLumpyVolume(int64_t nx, int64_t ny, int64_t nz,
                                                       uint32_t seed = 1,
                                                       glm::dvec3 spacing = glm::dvec3(1.0)) {
    return makeVolume(
        nx, ny, nz,
        [seed](int64_t i, int64_t j, int64_t k) {
            uint32_t h =
                uint32_t(i * 73856093) ^ uint32_t(j * 19349663) ^ uint32_t(k * 83492791) ^ seed;
            h ^= h >> 13;
            h *= 0x5bd1e995u;
            h ^= h >> 15;
            if (k == 1) return 0.0f;      // an empty slice
            if (h % 5 == 0) return 0.0f;  // scattered empty voxels
            return float(1 + h % 100);
        },
        spacing);
}

}  // namespace mcvr::test
