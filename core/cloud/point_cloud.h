#pragma once
// A whole point cloud in memory, in generation order: what a sampler fills
// and what the cloud writer stores. Samplers place samples out of order
// (slab by slab), so storage is indexed by the generation index k.
// Optional per-sample attributes (header.attributes) live in one byte array
// each; an X-ray cloud has none and pays nothing for them.

#include <cassert>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/cloud/cloud_header.h"
#include "core/util/uninitialized.h"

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

/// Throws ArgumentError when `block` holds samples but no data for its
/// encoding: a renderer's check of what a caller hands it.
void checkPositionBlock(const PositionBlock& block);

class PointCloud {
  public:
    /// Storage for header.sampleCount samples (zero positions, zero
    /// attribute bytes). Throws CloudError for an unknown attribute name.
    explicit PointCloud(CloudHeader header);
    /// Tag for the constructor below.
    struct Unwritten {};
    /// Storage for header.sampleCount samples whose positions are left
    /// unwritten (attribute bytes are zero), for a sampler that sets every
    /// one: zeroing them first would cost a pass over the whole cloud.
    PointCloud(CloudHeader header, Unwritten);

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

    /// 1 / the extent of the frame, by which set() scales UNorm16 positions.
    const glm::dvec3& inverseExtent() const { return invExtent_; }

    PositionBlock positions() const;
    /// Bytes of stored positions per sample (6 or 12).
    int bytesPerSample() const;

    /// Stored positions, 3 per sample; empty unless the encoding is UNorm16.
    std::span<uint16_t> unorm16() { return unorm16_; }
    std::span<const uint16_t> unorm16() const { return unorm16_; }
    /// Stored positions, 3 per sample; empty unless the encoding is Float32.
    std::span<float> float32() { return float32_; }
    std::span<const float> float32() const { return float32_; }

    /// Number of attributes: header().attributes.size().
    size_t attributeCount() const { return attributes_.size(); }
    /// Bytes per sample of attribute `index`.
    int attributeStride(size_t index) const { return strides_[index]; }
    /// Bytes of attribute `index`; sample k's value is at k * attributeStride(index).
    std::span<uint8_t> attribute(size_t index) { return attributes_[index]; }
    std::span<const uint8_t> attribute(size_t index) const { return attributes_[index]; }
    /// Index of the attribute called `name`, if the cloud has it.
    std::optional<size_t> findAttribute(std::string_view name) const;
    /// Appends attribute `name` (zero bytes for every sample) to the cloud and
    /// to header().attributes, for passes that run after sampling (normals);
    /// returns its index. Throws CloudError for an unknown or present name.
    size_t addAttribute(const std::string& name);

    /// Keeps the first min(n, size()) samples (a prefix is a valid cloud),
    /// zero-fills any new ones, and sets header().sampleCount to n.
    void resize(uint64_t n);
    /// Reserves storage for n samples, so that growing by resize() up to n
    /// does not reallocate.
    void reserve(uint64_t n);

  private:
    // Rounds to the nearest step. Clamping before the conversion lets the
    // truncating cast round, with no call to floor (x86-64's baseline has
    // no rounding instruction); the comparisons also send NaN to 0.
    static uint16_t quantize(double t) {
        const double q = t * 65535.0 + 0.5;
        return static_cast<uint16_t>(q >= 1.0 ? (q < 65535.0 ? q : 65535.0) : 0.0);
    }

    CloudHeader header_;
    glm::dvec3 invExtent_;
    void resizePositions(size_t count, bool zero);

    UninitializedVector<uint16_t> unorm16_;
    UninitializedVector<float> float32_;
    std::vector<int> strides_;
    std::vector<std::vector<uint8_t>> attributes_;
};

}  // namespace mcvr
