#pragma once
// Pixel indices of blocks of stored positions: the projection every scatter
// loop shares (X-ray counts, weighted sums, set-coded chunks decoded into an
// image), so that all of them put every sample in the same pixel, the one
// PixelMap's double arithmetic gives.

#include <array>
#include <cstdint>

#include "core/render/camera.h"
#include "core/render/pixel_map.h"

namespace mcvr {

/// Samples a scatter loop projects at a time: their indices (2 KiB) and
/// positions stay in the first-level cache until they are counted.
inline constexpr int kPixelBlock = 512;

/// Projects stored positions to pixel indices y S + x, where (x, y) are the
/// floors of the continuous coordinates that PixelMap's rows give in double
/// precision, evaluated term by term in the order m0 a + m1 b + m2 c + m3
/// (then divided by the third row for perspective) and S is the row stride
/// of the image counted into (W, or more where rows of a power of two
/// apart would share cache sets). A sample outside the image, or dropped
/// by perspective, gets outside() = S H, so that a count image with one
/// extra slot needs no branch.
///
/// With AVX-512 (F, BW, DQ, VL) unorm16 positions are projected sixteen at a
/// time in single precision with fused multiply-adds (perspective through a
/// reciprocal). The float result is within a bound E of the double one (a
/// few float roundings of the largest terms, see pixel_indices.cpp), so
/// where it lies farther than E from every integer both have the same
/// floor. The rare groups with a coordinate within E of an integer, which
/// could fall into a neighbouring pixel, or with a depth within its bound
/// of the near plane, are projected again in double precision the scalar
/// way. Every index is thus the scalar loop's, bit for bit.
class PixelIndexer {
  public:
    /// `map` for images of `size` (1 .. kMaxImageSide a side) with rows
    /// `stride` >= size.width pixels apart (0: size.width).
    PixelIndexer(const PixelMap& map, ImageSize size, int stride = 0);

    uint32_t outside() const { return outside_; }
    const PixelMap& map() const { return map_; }
    ImageSize size() const { return size_; }
    int stride() const { return stride_; }

    /// index[k] for the n samples at q (3 values each), any n >= 0.
    void project(const uint16_t* q, int n, uint32_t* index) const;
    void project(const float* q, int n, uint32_t* index) const;

    /// The same without vector instructions: the reference every form matches.
    void projectScalar(const uint16_t* q, int n, uint32_t* index) const;
    void projectScalar(const float* q, int n, uint32_t* index) const;

    /// Whether project() of unorm16 positions takes the single-precision
    /// path (AVX-512, and for orthographic maps error bounds below a
    /// quarter pixel).
    bool singlePrecision() const { return useSingle_; }

    /// The rows of the single-precision path, rounded to float, and what
    /// it compares with (pixel_indices.cpp): the rows' error bounds, the
    /// image centre, and the depths beyond which perspective surely keeps
    /// or drops a sample.
    struct SingleRows {
        std::array<float, 12> m{};
        std::array<float, 3> bound{};
        std::array<float, 2> centre{};
        float keepDepth = 0.0f, dropDepth = 0.0f;
    };

  private:
    template <typename Stored>
    void scalar(const Stored* q, int n, uint32_t* index) const;
    template <typename Stored>
    void projectVector(const Stored* q, int n, uint32_t* index) const;

    PixelMap map_;
    ImageSize size_;
    int stride_;
    uint32_t outside_;
    bool useSingle_ = false;
    SingleRows single_;
};

}  // namespace mcvr
