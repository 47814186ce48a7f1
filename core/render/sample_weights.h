#pragma once
// The per-sample factors the weighted splats multiply each shading weight
// by, a block at a time: the depth cue d(t) of CONVENTIONS.md, zero for the
// samples outside the image, beside the one the sample adds to its pixel's
// count. The scatter loop then adds (s d, s d, s d, 1) or (d, 1) to its pixel
// with one vector multiply and one vector add.

#include <array>
#include <cstdint>

#include "core/cloud/cloud_header.h"
#include "core/render/camera.h"
#include "core/shading/depth_cue.h"

namespace mcvr {

/// Floats per sample of a factor block: (d, d, d, inside) for three
/// channels, (d, inside) for one.
inline constexpr int factorStride(int channels) {
    return channels == 3 ? 4 : 2;
}

/// The factors of one view and depth cue. With the cue off d is 1; the
/// linear cue is computed as the scalar loop did, t in double and d
/// rounded to float once; the exponential one takes exp in float, within
/// two units in the last place of std::exp with AVX-512.
class SampleWeights {
  public:
    SampleWeights(const CloudHeader& header, PositionEncoding encoding, const Camera& camera,
                  const DepthCue& cue);

    /// factors[stride k ...] for the n samples at q (3 values each), whose
    /// pixel indices are index[k] (`outside` for those outside the image).
    void fill(const uint16_t* q, const uint32_t* index, int n, uint32_t outside, int stride,
              float* factors) const;
    void fill(const float* q, const uint32_t* index, int n, uint32_t outside, int stride,
              float* factors) const;

    /// The same without vector instructions (std::exp for the exponential cue).
    void fillScalar(const uint16_t* q, const uint32_t* index, int n, uint32_t outside, int stride,
                    float* factors) const;
    void fillScalar(const float* q, const uint32_t* index, int n, uint32_t outside, int stride,
                    float* factors) const;

  private:
    template <typename Stored>
    void scalar(const Stored* q, const uint32_t* index, int n, uint32_t outside, int stride,
                float* factors) const;

    /// t = dot(world, forward) / R as an affine function of stored coordinates.
    std::array<double, 4> depth_{};
    DepthCue cue_;
};

}  // namespace mcvr
