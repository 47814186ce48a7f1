#pragma once
// Shared pieces of the shading tests: the central differences of a volume in
// memory computed the plain way (for checking the slab-wise passes), and the
// decoded positions and normals of a cloud.

#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "core/cloud/point_cloud.h"
#include "core/shading/normal_encoding.h"
#include "core/volume/slab_source.h"

namespace mcvr::test {

/// f at (i, j, k), 0 outside the volume.
inline double sampleOrZero(const InMemoryVolume& v, int64_t i, int64_t j, int64_t k) {
    const auto& d = v.info().dims;
    if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2]) return 0.0;
    return v.at(i, j, k);
}

/// The central-difference gradient at grid point (i, j, k), per millimetre.
inline glm::dvec3 gridGradient(const InMemoryVolume& v, int64_t i, int64_t j, int64_t k) {
    const glm::dvec3 s = v.info().spacing;
    return {(sampleOrZero(v, i + 1, j, k) - sampleOrZero(v, i - 1, j, k)) / (2 * s.x),
            (sampleOrZero(v, i, j + 1, k) - sampleOrZero(v, i, j - 1, k)) / (2 * s.y),
            (sampleOrZero(v, i, j, k + 1) - sampleOrZero(v, i, j, k - 1)) / (2 * s.z)};
}

/// |grad| at every grid point, as a volume of the same geometry.
inline InMemoryVolume gradientMagnitudes(const InMemoryVolume& v) {
    const auto& d = v.info().dims;
    std::vector<float> g;
    g.reserve(size_t(v.info().voxelCount()));
    for (int64_t k = 0; k < d[2]; ++k)
        for (int64_t j = 0; j < d[1]; ++j)
            for (int64_t i = 0; i < d[0]; ++i)
                g.push_back(float(glm::length(gridGradient(v, i, j, k))));
    return InMemoryVolume(v.info(), std::move(g));
}

/// Voxel-index position of stored sample k.
inline glm::dvec3 positionOf(const PointCloud& cloud, uint64_t k) {
    if (cloud.header().positions == PositionEncoding::Float32)
        return {cloud.float32()[3 * k], cloud.float32()[3 * k + 1], cloud.float32()[3 * k + 2]};
    const uint16_t* q = &cloud.unorm16()[3 * k];
    return cloud.header().frame.decode(glm::dvec3(q[0], q[1], q[2]));
}

/// The stored normal code of sample k.
inline uint16_t normalCodeOf(const PointCloud& cloud, uint64_t k) {
    const auto index = cloud.findAttribute("normal_oct16");
    return loadOct16(cloud.attribute(*index).data() + 2 * k);
}

}  // namespace mcvr::test
