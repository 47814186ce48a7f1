#include "core/render/sample_weights.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "core/render/position_lanes.h"
#include "core/util/cpu_features.h"

namespace mcvr {

namespace {

std::array<double, 4> depthRow(const CloudHeader& header, PositionEncoding encoding,
                               const Camera& camera) {
    const VolumeInfo& v = header.volume;
    const bool unorm = encoding == PositionEncoding::UNorm16;
    const glm::dvec3 lo = unorm ? header.frame.lo : glm::dvec3(0.0);
    const glm::dvec3 step = unorm ? (header.frame.hi - header.frame.lo) / 65535.0 : glm::dvec3(1.0);
    const glm::dvec3 f = camera.forward() / camera.radius();
    const glm::dvec3 g = step * v.spacing * f;
    return {g.x, g.y, g.z, glm::dot(v.indexToWorld(lo), f)};
}

// ---- AVX-512 ----------------------------------------------------------------

MCVR_X8_WARNINGS_OFF

/// exp(x) in float (Cephes' expf): x = n ln 2 + r, |r| <= ln 2 / 2, exp(r)
/// by a degree-7 polynomial and 2^n by scalef; about one unit in the last
/// place, zero below -103.9 and infinite above 88.8 as expf.
MCVR_TARGET_AVX512DQ inline __m512 exp16(__m512 x) {
    x = _mm512_min_ps(_mm512_max_ps(x, _mm512_set1_ps(-104.0f)), _mm512_set1_ps(100.0f));
    const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504f)),
                                          _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693359375f), x);
    r = _mm512_fnmadd_ps(n, _mm512_set1_ps(-2.12194440e-4f), r);
    __m512 p = _mm512_set1_ps(1.9875691500e-4f);
    for (const float c :
         {1.3981999507e-3f, 8.3334519073e-3f, 4.1665795894e-2f, 1.6666665459e-1f, 5.0000001201e-1f})
        p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(c));
    const __m512 y =
        _mm512_fmadd_ps(_mm512_mul_ps(p, r), r, _mm512_add_ps(r, _mm512_set1_ps(1.0f)));
    return _mm512_scalef_ps(y, n);
}

MCVR_TARGET_AVX512DQ inline __m256 exp8(__m256 x) {
    return _mm512_castps512_ps256(exp16(_mm512_castps256_ps512(x)));
}

/// d of eight samples, as the scalar loop but for exp8.
MCVR_TARGET_AVX512DQ inline __m256 cue8(const lanes::Lanes8& p, const double* depth,
                                        const DepthCue& cue) {
    if (cue.kind == DepthCueKind::Off) return _mm256_set1_ps(1.0f);
    const __m512d t = lanes::rowDouble(depth, p);
    if (cue.kind == DepthCueKind::Linear) {
        const __m512d d = x8::mul(x8::splat(0.5), x8::sub(x8::splat(1.0), t));
        return _mm512_cvtpd_ps(
            _mm512_min_pd(_mm512_max_pd(d, _mm512_setzero_pd()), x8::splat(1.0)));
    }
    return exp8(_mm512_cvtpd_ps(x8::mul(x8::splat(-cue.strength), x8::add(t, x8::splat(1.0)))));
}

/// The factors of eight samples, interleaved: `Stride` floats a sample.
template <int Stride>
MCVR_TARGET_AVX512DQ inline void store8(__m256 d, __mmask8 inside, float* out) {
    const __m512 dv = _mm512_castps256_ps512(_mm256_maskz_mov_ps(inside, d));
    const __m512 in = _mm512_castps256_ps512(_mm256_maskz_mov_ps(inside, _mm256_set1_ps(1.0f)));
    // Index 16 + i is sample i's inside flag, i its d.
    if constexpr (Stride == 4) {
        alignas(64) static constexpr int32_t kLo[16] = {0, 0, 0, 16, 1, 1, 1, 17,
                                                        2, 2, 2, 18, 3, 3, 3, 19};
        alignas(64) static constexpr int32_t kHi[16] = {4, 4, 4, 20, 5, 5, 5, 21,
                                                        6, 6, 6, 22, 7, 7, 7, 23};
        _mm512_storeu_ps(out, _mm512_permutex2var_ps(dv, _mm512_load_si512(kLo), in));
        _mm512_storeu_ps(out + 16, _mm512_permutex2var_ps(dv, _mm512_load_si512(kHi), in));
    } else {
        alignas(64) static constexpr int32_t kPairs[16] = {0, 16, 1, 17, 2, 18, 3, 19,
                                                           4, 20, 5, 21, 6, 22, 7, 23};
        _mm512_storeu_ps(out, _mm512_permutex2var_ps(dv, _mm512_load_si512(kPairs), in));
    }
}

template <int Stride, typename Stored>
MCVR_TARGET_AVX512DQ void fillAvx512(const Stored* q, const uint32_t* index, int n,
                                     uint32_t outside, const double* depth, const DepthCue& cue,
                                     float* factors) {
    for (int k = 0; k < n; k += 8) {
        const int lanes = std::min(8, n - k);
        const __mmask8 valid = __mmask8((1u << lanes) - 1);
        const __m256i pixel = _mm256_maskz_loadu_epi32(valid, index + k);
        const __mmask8 inside =
            valid & _mm256_cmpneq_epi32_mask(pixel, _mm256_set1_epi32(int(outside)));
        const __m256 d = cue.kind == DepthCueKind::Off
                             ? _mm256_set1_ps(1.0f)
                             : cue8(lanes::load8(q + 3 * k, lanes), depth, cue);
        if (lanes == 8) {
            store8<Stride>(d, inside, factors + Stride * k);
        } else {
            alignas(64) float last[8 * Stride];
            store8<Stride>(d, inside, last);
            std::copy(last, last + Stride * lanes, factors + Stride * k);
        }
    }
}

MCVR_X8_WARNINGS_ON

template <typename Stored>
void fillVector(const Stored* q, const uint32_t* index, int n, uint32_t outside, int stride,
                const double* depth, const DepthCue& cue, float* factors) {
    if (stride == 4)
        fillAvx512<4>(q, index, n, outside, depth, cue, factors);
    else
        fillAvx512<2>(q, index, n, outside, depth, cue, factors);
    clearUpperVectorState();
}

}  // namespace

SampleWeights::SampleWeights(const CloudHeader& header, PositionEncoding encoding,
                             const Camera& camera, const DepthCue& cue)
    : depth_(depthRow(header, encoding, camera)), cue_(cue) {}

template <typename Stored>
void SampleWeights::scalar(const Stored* q, const uint32_t* index, int n, uint32_t outside,
                           int stride, float* factors) const {
    const auto& m = depth_;
    for (int k = 0; k < n; ++k, q += 3) {
        float d = 1.0f;
        if (cue_.kind != DepthCueKind::Off) {
            const double a = q[0], b = q[1], c = q[2];
            const double t = m[0] * a + m[1] * b + m[2] * c + m[3];
            d = cue_.kind == DepthCueKind::Linear
                    ? static_cast<float>(std::clamp(0.5 * (1.0 - t), 0.0, 1.0))
                    : std::exp(static_cast<float>(-cue_.strength * (t + 1.0)));
        }
        const bool inside = index[k] != outside;
        float* f = factors + stride * k;
        for (int c = 0; c + 1 < stride; ++c) f[c] = inside ? d : 0.0f;
        f[stride - 1] = inside ? 1.0f : 0.0f;
    }
}

void SampleWeights::fill(const uint16_t* q, const uint32_t* index, int n, uint32_t outside,
                         int stride, float* factors) const {
    if (hasAvx512Dq())
        return fillVector(q, index, n, outside, stride, depth_.data(), cue_, factors);
    scalar(q, index, n, outside, stride, factors);
}

void SampleWeights::fill(const float* q, const uint32_t* index, int n, uint32_t outside, int stride,
                         float* factors) const {
    if (hasAvx512Dq())
        return fillVector(q, index, n, outside, stride, depth_.data(), cue_, factors);
    scalar(q, index, n, outside, stride, factors);
}

void SampleWeights::fillScalar(const uint16_t* q, const uint32_t* index, int n, uint32_t outside,
                               int stride, float* factors) const {
    scalar(q, index, n, outside, stride, factors);
}

void SampleWeights::fillScalar(const float* q, const uint32_t* index, int n, uint32_t outside,
                               int stride, float* factors) const {
    scalar(q, index, n, outside, stride, factors);
}

}  // namespace mcvr
