#pragma once
// Hand-made clouds for the render tests: a volume header, positions in both
// encodings, and the straightforward per-point projection that the fast
// accumulator must reproduce exactly.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/render/camera.h"

namespace mcvr::test {

/// An anisotropic 10 x 20 x 30 volume with the tent kernel's frame.
inline CloudHeader testHeader(PositionEncoding encoding) {
    CloudHeader h;
    h.volume.dims = {10, 20, 30};
    h.volume.spacing = {1.0, 0.5, 0.8};
    h.volume.name = "test";
    h.positions = encoding;
    h.frame.lo = glm::dvec3(-1.0);
    h.frame.hi = glm::dvec3(10.0, 20.0, 30.0);
    return h;
}

/// Stored positions of either encoding and the block viewing them.
struct Positions {
    PositionEncoding encoding;
    std::vector<uint16_t> unorm16;
    std::vector<float> float32;

    uint64_t size() const {
        return (encoding == PositionEncoding::UNorm16 ? unorm16.size() : float32.size()) / 3;
    }
    PositionBlock block() const {
        PositionBlock b;
        b.encoding = encoding;
        b.unorm16 = unorm16.empty() ? nullptr : unorm16.data();
        b.float32 = float32.empty() ? nullptr : float32.data();
        b.count = size();
        return b;
    }
    /// Appends voxel-index position u, quantized as PointCloud::set does.
    void push(const CloudHeader& h, const glm::dvec3& u) {
        if (encoding == PositionEncoding::Float32) {
            for (int a = 0; a < 3; ++a) float32.push_back(static_cast<float>(u[a]));
            return;
        }
        for (int a = 0; a < 3; ++a) {
            const double t = (u[a] - h.frame.lo[a]) / (h.frame.hi[a] - h.frame.lo[a]);
            unorm16.push_back(
                static_cast<uint16_t>(std::clamp(std::floor(t * 65535.0 + 0.5), 0.0, 65535.0)));
        }
    }
    /// Voxel-index position of stored sample k.
    glm::dvec3 voxelIndex(const CloudHeader& h, uint64_t k) const {
        if (encoding == PositionEncoding::Float32)
            return {float32[3 * k], float32[3 * k + 1], float32[3 * k + 2]};
        return h.frame.decode({unorm16[3 * k], unorm16[3 * k + 1], unorm16[3 * k + 2]});
    }
};

/// n positions uniform over `lo`..`hi` in voxel-index coordinates.
inline Positions randomPositions(const CloudHeader& h, uint64_t n, uint64_t seed, glm::dvec3 lo,
                                 glm::dvec3 hi) {
    Positions p{h.positions, {}, {}};
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (uint64_t k = 0; k < n; ++k)
        p.push(h, lo + (hi - lo) * glm::dvec3(unit(rng), unit(rng), unit(rng)));
    return p;
}

/// The obvious loop: decode, indexToWorld, Camera::project, floor, count.
inline std::vector<uint32_t> scalarCounts(const CloudHeader& h, const Positions& p,
                                          const Camera& camera) {
    const ImageSize s = camera.size();
    std::vector<uint32_t> counts(static_cast<size_t>(s.pixels()), 0);
    for (uint64_t k = 0; k < p.size(); ++k) {
        const glm::dvec2 xy = camera.project(h.volume.indexToWorld(p.voxelIndex(h, k)));
        if (!(xy.x >= 0 && xy.x < s.width && xy.y >= 0 && xy.y < s.height)) continue;
        ++counts[static_cast<size_t>(std::floor(xy.y) * s.width + std::floor(xy.x))];
    }
    return counts;
}

/// The voxel-index position whose world point projects (orthographically) to
/// the centre of pixel (u, v), `along` world units in front of the origin plane.
inline glm::dvec3 pixelCentre(const CloudHeader& h, const Camera& camera, int u, int v,
                              double along = 0.0) {
    const ImageSize s = camera.size();
    const double p = camera.pixelSize();
    const glm::dvec3 world = ((u + 0.5) - 0.5 * s.width) * p * camera.right() +
                             (0.5 * s.height - (v + 0.5)) * p * camera.up() +
                             along * camera.forward();
    return (world + 0.5 * h.volume.extent()) / h.volume.spacing - 0.5;
}

}  // namespace mcvr::test
