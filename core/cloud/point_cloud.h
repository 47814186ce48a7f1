#pragma once
// A whole point cloud in memory, in generation order: what a sampler fills
// and what the cloud writer stores. Samplers place samples out of order
// (slab by slab), so storage is indexed by the generation index k.

#include <cassert>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "core/cloud/cloud_header.h"

namespace mcvr {

/// A read-only view of consecutive stored positions, as a renderer takes them.
struct PositionBlock {
    PositionEncoding encoding = PositionEncoding::UNorm16;
    const uint16_t* unorm16 = nullptr;  ///< 3 per sample when encoding is UNorm16
    const float* float32 = nullptr;     ///< 3 per sample when encoding is Float32
    uint64_t count = 0;

    PositionBlock subblock(uint64_t first, uint64_t n) const {
        assert(first + n <= count);
        PositionBlock b = *this;
        if (unorm16) b.unorm16 += 3 * first;
        if (float32) b.float32 += 3 * first;
        b.count = n;
        return b;
    }
};

class PointCloud {
public:
    explicit PointCloud(CloudHeader header);

    const CloudHeader& header() const { return header_; }
    CloudHeader& header() { return header_; }
    uint64_t size() const { return header_.sampleCount; }

    /// Stores sample k at voxel-index position u (clamped into the frame).
    void set(uint64_t k, const glm::dvec3& u) {
        assert(k < size());
        if (header_.positions == PositionEncoding::UNorm16) {
            const glm::dvec3 t = (u - header_.frame.lo) * invExtent_;
            uint16_t* q = &unorm16_[3 * k];
            for (int a = 0; a < 3; ++a) q[a] = quantize(t[a]);
        } else {
            float* f = &float32_[3 * k];
            for (int a = 0; a < 3; ++a) f[a] = static_cast<float>(u[a]);
        }
    }

    PositionBlock positions() const;
    /// Bytes of stored positions per sample (6 or 12).
    int bytesPerSample() const;

private:
    static uint16_t quantize(double t) {
        const double q = std::floor(t * 65535.0 + 0.5);
        return static_cast<uint16_t>(q < 0.0 ? 0.0 : (q > 65535.0 ? 65535.0 : q));
    }

    CloudHeader header_;
    glm::dvec3 invExtent_;
    std::vector<uint16_t> unorm16_;
    std::vector<float> float32_;
};

}  // namespace mcvr
