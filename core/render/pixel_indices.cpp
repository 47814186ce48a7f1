#include "core/render/pixel_indices.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>

#include <immintrin.h>

#include "core/render/position_lanes.h"
#include "core/util/cpu_features.h"

namespace mcvr {

namespace {

/// Continuous pixel coordinates of one stored position: 6 multiply-adds
/// (plus 3 and a divide for perspective); false when a perspective map
/// drops the point. Every vector form below reproduces its roundings.
template <typename Stored, bool Perspective>
[[gnu::always_inline]] inline bool project(const PixelMap& map, const Stored* q, double& x,
                                           double& y) {
    const std::array<double, 12>& m = map.m;
    const double a = q[0], b = q[1], c = q[2];
    x = m[0] * a + m[1] * b + m[2] * c + m[3];
    y = m[4] * a + m[5] * b + m[6] * c + m[7];
    if constexpr (Perspective) {
        const double z = m[8] * a + m[9] * b + m[10] * c + m[11];
        if (!(z > map.nearDepth)) return false;
        const double inv = 1.0 / z;
        x *= inv;
        y *= inv;
    }
    return true;
}

/// The image the indices are for: its size, its row stride and its extra
/// slot for the samples outside it.
struct IndexImage {
    ImageSize size;
    int64_t stride;
    uint32_t outside;
};

template <typename Stored, bool Perspective>
void scalarIndices(const Stored* q, int n, const PixelMap& map, const IndexImage& image,
                   uint32_t* index) {
    const double w = image.size.width, h = image.size.height;
    const int64_t stride = image.stride;
    const uint32_t outside = image.outside;
    for (int k = 0; k < n; ++k) {
        double x, y;
        bool inside = project<Stored, Perspective>(map, q + 3 * k, x, y);
        inside = inside && x >= 0.0 && x < w && y >= 0.0 && y < h;
        // Converted only when inside, where the result is in range.
        const int64_t pixel = int64_t(inside ? y : 0.0) * stride + int64_t(inside ? x : 0.0);
        index[k] = inside ? uint32_t(pixel) : outside;
    }
}

/// The largest |m0 a| + |m1 b| + |m2 c| + |m3| of a row over the unorm16 cube.
double rowMagnitude(const double* m) {
    return 65535.0 * (std::abs(m[0]) + std::abs(m[1]) + std::abs(m[2])) + std::abs(m[3]);
}

/// The same over the cube of centred coordinates, q - 32768.
double centredMagnitude(const double* m) {
    return 32768.0 * (std::abs(m[0]) + std::abs(m[1]) + std::abs(m[2])) + std::abs(m[3]);
}

}  // namespace

// ---- AVX-512 ----------------------------------------------------------------

namespace {

#define MCVR_AVX512 MCVR_TARGET_AVX512DQ
MCVR_X8_WARNINGS_OFF

using lanes::Lanes16;
using lanes::Lanes8;
using lanes::load16;
using lanes::load8;
using lanes::rowDouble;

/// The double-precision form of scalarIndices for eight samples (fewer in
/// the last group), the same roundings and so the same indices.
template <bool Perspective, typename Stored>
MCVR_AVX512 void doubleIndices8(const Stored* q, int lanes, const PixelMap& map,
                                const IndexImage& image, uint32_t* index) {
    const ImageSize size = image.size;
    const Lanes8 p = load8(q, lanes);
    __m512d x = rowDouble(&map.m[0], p.a, p.b, p.c);
    __m512d y = rowDouble(&map.m[4], p.a, p.b, p.c);
    __mmask8 inside = 0xff;
    if constexpr (Perspective) {
        const __m512d z = rowDouble(&map.m[8], p.a, p.b, p.c);
        inside = _mm512_cmp_pd_mask(z, _mm512_set1_pd(map.nearDepth), _CMP_GT_OQ);
        const __m512d inv = x8::div(x8::splat(1.0), z);
        x = x8::mul(x, inv);
        y = x8::mul(y, inv);
    }
    const __m512d zero = _mm512_setzero_pd();
    inside &= _mm512_cmp_pd_mask(x, zero, _CMP_GE_OQ) &
              _mm512_cmp_pd_mask(x, _mm512_set1_pd(size.width), _CMP_LT_OQ) &
              _mm512_cmp_pd_mask(y, zero, _CMP_GE_OQ) &
              _mm512_cmp_pd_mask(y, _mm512_set1_pd(size.height), _CMP_LT_OQ);
    // Truncation of the coordinates inside, which are >= 0: their floor.
    const __m256i pixel = _mm256_add_epi32(
        _mm256_mullo_epi32(_mm512_cvttpd_epi32(y), _mm256_set1_epi32(int(image.stride))),
        _mm512_cvttpd_epi32(x));
    _mm256_mask_storeu_epi32(
        index, __mmask8((1u << lanes) - 1),
        _mm256_mask_blend_epi32(inside, _mm256_set1_epi32(int(image.outside)), pixel));
}

template <bool Perspective, typename Stored>
MCVR_AVX512 void doubleIndices(const Stored* q, int n, const PixelMap& map, const IndexImage& image,
                               uint32_t* index) {
    for (int k = 0; k < n; k += 8)
        doubleIndices8<Perspective>(q + 3 * k, std::min(8, n - k), map, image, index + k);
}

/// The rows as float vectors, and what the single-precision forms compare with.
struct FloatRows {
    __m512 m[12];
    __m512 bound[3];
    __m512 centre[2];
    __m512 keepDepth, dropDepth;
    __m512i width, height, stride, outside;
};

MCVR_AVX512 FloatRows floatRows(const PixelIndexer::SingleRows& single, const IndexImage& image) {
    const ImageSize size = image.size;
    FloatRows r;
    for (int i = 0; i < 12; ++i) r.m[i] = _mm512_set1_ps(single.m[size_t(i)]);
    for (int i = 0; i < 3; ++i) r.bound[i] = _mm512_set1_ps(single.bound[size_t(i)]);
    for (int i = 0; i < 2; ++i) r.centre[i] = _mm512_set1_ps(single.centre[size_t(i)]);
    r.keepDepth = _mm512_set1_ps(single.keepDepth);
    r.dropDepth = _mm512_set1_ps(single.dropDepth);
    r.width = _mm512_set1_epi32(size.width);
    r.height = _mm512_set1_epi32(size.height);
    r.stride = _mm512_set1_epi32(int(image.stride));
    r.outside = _mm512_set1_epi32(int(image.outside));
    return r;
}

/// One row over centred coordinates.
MCVR_AVX512 inline __m512 rowFloat(const __m512* m, const Lanes16& p) {
    return _mm512_fmadd_ps(p.c, m[2], _mm512_fmadd_ps(p.b, m[1], _mm512_fmadd_ps(p.a, m[0], m[3])));
}

/// q - 32768 on each axis, exact.
MCVR_AVX512 inline Lanes16 centred(const Lanes16& p) {
    const __m512 half = _mm512_set1_ps(32768.0f);
    return {_mm512_sub_ps(p.a, half), _mm512_sub_ps(p.b, half), _mm512_sub_ps(p.c, half)};
}

/// Lanes whose coordinate lies within `bound` of an integer.
MCVR_AVX512 inline __mmask16 nearInteger(__m512 x, __m512 bound) {
    // reduce(x, 8): x minus x rounded to nearest, exactly.
    return _mm512_cmp_ps_mask(_mm512_abs_ps(_mm512_reduce_ps(x, 8)), bound, _CMP_LE_OQ);
}

/// Lanes surely outside [0, side): x + bound < 0 or x - bound > side,
/// which the float sums decide correctly (rounding keeps the sign of a sum
/// and the order against a representable side).
MCVR_AVX512 inline __mmask16 surelyOutside(__m512 x, __m512 bound, int side) {
    return _mm512_cmp_ps_mask(_mm512_add_ps(x, bound), _mm512_setzero_ps(), _CMP_LT_OQ) |
           _mm512_cmp_ps_mask(_mm512_sub_ps(x, bound), _mm512_set1_ps(float(side)), _CMP_GT_OQ);
}

constexpr int kFloor = _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC;

/// Pixel indices of the floors of x and y where `inside`, outside elsewhere.
MCVR_AVX512 inline __m512i pixelOf(__m512 x, __m512 y, __mmask16 inside, const FloatRows& r) {
    const __m512i ix = _mm512_cvt_roundps_epi32(x, kFloor),
                  iy = _mm512_cvt_roundps_epi32(y, kFloor);
    // Floors below zero or too large to convert are huge as unsigned.
    inside &= _mm512_cmplt_epu32_mask(ix, r.width) & _mm512_cmplt_epu32_mask(iy, r.height);
    return _mm512_mask_blend_epi32(inside, r.outside,
                                   _mm512_add_epi32(_mm512_mullo_epi32(iy, r.stride), ix));
}

/// Of the lanes with a coordinate within its bound of an integer, those
/// that could fall inside the image: the ones to project in double.
MCVR_AVX512 inline __mmask16 unsureLanes(__m512 x, __m512 y, __m512 bx, __m512 by, ImageSize size,
                                         __mmask16 candidates) {
    const __mmask16 near = candidates & (nearInteger(x, bx) | nearInteger(y, by));
    if (near == 0) [[likely]]
        return 0;
    return near & ~surelyOutside(x, bx, size.width) & ~surelyOutside(y, by, size.height);
}

/// Orthographic indices of up to 16 samples in single precision. Returns
/// the lanes that need the double-precision form.
MCVR_AVX512 inline __mmask16 orthoFloat16(const Lanes16& p, const FloatRows& r, ImageSize size,
                                          __m512i& pixel) {
    const __m512 x = rowFloat(&r.m[0], p), y = rowFloat(&r.m[4], p);
    pixel = pixelOf(x, y, 0xffff, r);
    return unsureLanes(x, y, r.bound[0], r.bound[1], size, 0xffff);
}

/// The same in perspective, where the rows give X' = X - c Z and Y' for the
/// image centre c, and x = c + X' / Z. X', Y' and Z are each within their
/// bound of the double rows (b for X' and Y', b_Z); where Z > 16 b_Z, X' / Z
/// (a reciprocal and a Newton step, 3 2^-24 relative) plus c is within
/// 1.07 (b + |x'| b_Z) / Z + 4 2^-24 |x'| + 2^-24 c of the double quotient,
/// and |x'| <= S / Z with S the larger magnitude of rows X' and Y'. So one
/// bound (A + B / Z) / Z + C serves both coordinates, A = 1.3 (b + 5 2^-24 S),
/// B = 1.3 S b_Z and C = 1.3 2^-24 c, with a margin for its own rounding.
MCVR_AVX512 inline __mmask16 perspFloat16(const Lanes16& p, const FloatRows& r, ImageSize size,
                                          __m512i& pixel) {
    const __m512 z = rowFloat(&r.m[8], p);
    const __mmask16 kept = _mm512_cmp_ps_mask(z, r.keepDepth, _CMP_GT_OQ);
    const __mmask16 undecided = ~(kept | _mm512_cmp_ps_mask(z, r.dropDepth, _CMP_LE_OQ));
    const __m512 r0 = _mm512_rcp14_ps(z);
    const __m512 inv = _mm512_fmadd_ps(r0, _mm512_fnmadd_ps(z, r0, _mm512_set1_ps(1.0f)), r0);
    const __m512 x = _mm512_fmadd_ps(rowFloat(&r.m[0], p), inv, r.centre[0]);
    const __m512 y = _mm512_fmadd_ps(rowFloat(&r.m[4], p), inv, r.centre[1]);
    pixel = pixelOf(x, y, kept, r);
    const __m512 bound =
        _mm512_fmadd_ps(_mm512_fmadd_ps(r.bound[1], r0, r.bound[0]), r0, r.bound[2]);
    return undecided | unsureLanes(x, y, bound, bound, size, kept);
}

template <bool Perspective>
MCVR_AVX512 inline __mmask16 float16(const Lanes16& p, const FloatRows& r, ImageSize size,
                                     __m512i& pixel) {
    if constexpr (Perspective)
        return perspFloat16(p, r, size, pixel);
    else
        return orthoFloat16(p, r, size, pixel);
}

/// The lanes of `redo` projected again the scalar way, one by one: rarely
/// more than one or two of a group.
template <bool Perspective>
void redoLanes(const uint16_t* q, unsigned redo, const PixelMap& map, const IndexImage& image,
               uint32_t* index) {
    for (; redo != 0; redo &= redo - 1) {
        const int lane = std::countr_zero(redo);
        scalarIndices<uint16_t, Perspective>(q + 3 * lane, 1, map, image, index + lane);
    }
}

template <bool Perspective>
MCVR_AVX512 void floatIndices(const uint16_t* q, int n, const PixelMap& map, const FloatRows& r,
                              const IndexImage& image, uint32_t* index) {
    const ImageSize size = image.size;
    int k = 0;
    for (; k + 16 <= n; k += 16) {
        __m512i pixel;
        const __mmask16 redo = float16<Perspective>(centred(load16(q + 3 * k)), r, size, pixel);
        _mm512_storeu_si512(index + k, pixel);
        if (redo != 0) [[unlikely]]
            redoLanes<Perspective>(q + 3 * k, redo, map, image, index + k);
    }
    if (k < n) {
        const int lanes = n - k;
        const __mmask16 valid = __mmask16((1u << lanes) - 1);
        __m512i pixel;
        const __mmask16 redo =
            float16<Perspective>(centred(load16(q + 3 * k, lanes)), r, size, pixel);
        _mm512_mask_storeu_epi32(index + k, valid, pixel);
        redoLanes<Perspective>(q + 3 * k, redo & valid, map, image, index + k);
    }
}

MCVR_AVX512 void singleIndices(const uint16_t* q, int n, const PixelMap& map,
                               const PixelIndexer::SingleRows& single, const IndexImage& image,
                               uint32_t* index) {
    const FloatRows r = floatRows(single, image);
    if (map.perspective)
        floatIndices<true>(q, n, map, r, image, index);
    else
        floatIndices<false>(q, n, map, r, image, index);
}

MCVR_X8_WARNINGS_ON
#undef MCVR_AVX512

}  // namespace

// ---- PixelIndexer -----------------------------------------------------------

PixelIndexer::PixelIndexer(const PixelMap& map, ImageSize size, int stride)
    : map_(map),
      size_(size),
      stride_(stride > 0 ? stride : size.width),
      outside_(uint32_t(int64_t(stride_) * size.height)) {
    // The float rows act on q - 32768, whose terms are half as large as
    // those of q; in perspective they give X - c Z and Y - c Z for the image
    // centre c, small near the view axis, instead of X and Y.
    std::array<double, 12> rows = map.m;
    const std::array<double, 2> centre{0.5 * size.width, 0.5 * size.height};
    if (map.perspective)
        for (size_t r = 0; r < 2; ++r)
            for (size_t i = 0; i < 4; ++i) rows[4 * r + i] -= centre[r] * rows[8 + i];
    for (size_t r = 0; r < 3; ++r)
        rows[4 * r + 3] += 32768.0 * (rows[4 * r] + rows[4 * r + 1] + rows[4 * r + 2]);
    for (size_t i = 0; i < 12; ++i) single_.m[i] = float(rows[i]);
    // A float row evaluated with fused multiply-adds rounds each coefficient
    // and each of its three sums once, by at most 2^-24 of the row's
    // magnitude S over the centred cube; the double evaluation adds six
    // roundings of 2^-53 of the original row's magnitude, and so does the
    // rewriting of the rows above. 5 * 2^-24 S and 2^-48 of those bound it.
    std::array<double, 3> bound{};
    for (size_t r = 0; r < 3; ++r)
        bound[r] = std::ldexp(5.0 * centredMagnitude(&rows[4 * r]), -24) +
                   std::ldexp(rowMagnitude(&map.m[4 * r]) +
                                  (r < 2 ? centre[r] * rowMagnitude(&map.m[8]) : 0.0),
                              -48);
    if (!map.perspective) {
        for (size_t r = 0; r < 2; ++r) single_.bound[r] = float(bound[r]);
        // Beyond a quarter pixel too many groups would need the double form.
        useSingle_ = hasAvx512Dq() && std::max(bound[0], bound[1]) < 0.25;
        return;
    }
    const double s = std::max(centredMagnitude(&rows[0]), centredMagnitude(&rows[4]));
    single_.bound[0] = float(1.3 * (std::max(bound[0], bound[1]) + std::ldexp(5.0 * s, -24)));
    single_.bound[1] = float(1.3 * s * bound[2]);
    single_.bound[2] = float(1.3 * std::ldexp(std::max(centre[0], centre[1]), -24));
    for (size_t r = 0; r < 2; ++r) single_.centre[r] = float(centre[r]);
    // Kept surely: Z > nearDepth + b_Z and Z > 16 b_Z; dropped surely: Z <= nearDepth - b_Z.
    const double keep = std::max(map.nearDepth + bound[2], 16.0 * bound[2]);
    single_.keepDepth = std::nextafter(float(keep), std::numeric_limits<float>::infinity());
    single_.dropDepth =
        std::nextafter(float(map.nearDepth - bound[2]), -std::numeric_limits<float>::infinity());
    useSingle_ = hasAvx512Dq();
}

template <typename Stored>
void PixelIndexer::scalar(const Stored* q, int n, uint32_t* index) const {
    if (map_.perspective)
        scalarIndices<Stored, true>(q, n, map_, {size_, stride_, outside_}, index);
    else
        scalarIndices<Stored, false>(q, n, map_, {size_, stride_, outside_}, index);
}

void PixelIndexer::projectScalar(const uint16_t* q, int n, uint32_t* index) const {
    scalar(q, n, index);
}

void PixelIndexer::projectScalar(const float* q, int n, uint32_t* index) const {
    scalar(q, n, index);
}

template <typename Stored>
void PixelIndexer::projectVector(const Stored* q, int n, uint32_t* index) const {
    const IndexImage image{size_, stride_, outside_};
    if constexpr (std::is_same_v<Stored, uint16_t>)
        if (useSingle_) {
            singleIndices(q, n, map_, single_, image, index);
            return clearUpperVectorState();
        }
    if (map_.perspective)
        doubleIndices<true>(q, n, map_, image, index);
    else
        doubleIndices<false>(q, n, map_, image, index);
    clearUpperVectorState();
}

void PixelIndexer::project(const uint16_t* q, int n, uint32_t* index) const {
    if (hasAvx512Dq()) return projectVector(q, n, index);
    scalar(q, n, index);
}

void PixelIndexer::project(const float* q, int n, uint32_t* index) const {
    if (hasAvx512Dq()) return projectVector(q, n, index);
    scalar(q, n, index);
}

}  // namespace mcvr
