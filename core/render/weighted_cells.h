#pragma once
// The partial images the weighted splats add into: per pixel the float sums
// of the current run of samples and the run's count, a float too (exact: a
// run holds at most WeightedAccumulator::kFloatRun samples), with full runs
// moved into double totals. The scatter loop over any source of samples
// (blocks of a worker's range, bands of a large image) is this one, so that
// every path adds the same weights in the same order.

#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/render/camera.h"
#include "core/render/weighted_accumulator.h"

namespace mcvr {

/// `stride` floats a pixel (factorStride): the channels' sums and the
/// count last. Full runs go to `spill`, stride doubles a pixel, allocated on
/// first need for `pixels` pixels.
struct CellImage {
    float* cells;
    int stride;
    std::vector<double>* spill;
    bool* spilled;
    int64_t pixels;
    double squares[3];
};

/// The count at which a run of a pixel is full.
inline constexpr float kRunEnd = float(WeightedAccumulator::kFloatRun);

/// A full run of a pixel moves into the double totals: no float partial
/// sum ever holds more than kFloatRun samples of one pixel.
inline void spillRun(CellImage& out, uint32_t pixel) {
    const size_t s = size_t(out.stride);
    std::vector<double>& spill = *out.spill;
    if (spill.empty()) spill.assign(static_cast<size_t>(out.pixels) * s, 0.0);
    *out.spilled = true;
    float* cell = out.cells + s * pixel;
    for (size_t c = 0; c < s; ++c) {
        spill[s * pixel + c] += cell[c];
        cell[c] = 0.0f;
    }
}

/// Adds the weights w (the count last) to the pixel; returns w w.
template <int Stride>
[[gnu::always_inline]] inline __m128 splat(CellImage& out, uint32_t pixel, __m128 w) {
    float* cell = out.cells + Stride * size_t(pixel);
    __m128 sum;
    if constexpr (Stride == 4) {
        sum = _mm_add_ps(_mm_loadu_ps(cell), w);
        _mm_storeu_ps(cell, sum);
    } else {
        sum = _mm_add_ps(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(cell))), w);
        _mm_store_sd(reinterpret_cast<double*>(cell), _mm_castps_pd(sum));
    }
    const __m128 count = _mm_shuffle_ps(sum, sum, Stride - 1);
    if (_mm_cvtss_f32(count) == kRunEnd) [[unlikely]]
        spillRun(out, pixel);
    return _mm_mul_ps(w, w);
}

/// Float sums of the squares into the double totals: each float sum holds
/// at most 16 squares.
inline void addSquares(CellImage& out, __m128 a, __m128 b, __m128 c, __m128 d) {
    alignas(16) float s[4];
    _mm_store_ps(s, _mm_add_ps(_mm_add_ps(a, b), _mm_add_ps(c, d)));
    for (int i = 0; i < 3; ++i) out.squares[i] += double(s[i]);
}

/// Each of n samples' weights into its pixel, in sample order, with four
/// sums of squares so that no chain of dependent adds runs through every
/// sample. `samples` gives pixel(k) and weight(k) (the count last).
template <int Stride, typename Samples>
void scatterSamples(const Samples& samples, int n, CellImage& out) {
    const __m128 zero = _mm_setzero_ps();
    int k = 0;
    while (k < n) {
        __m128 s0 = zero, s1 = zero, s2 = zero, s3 = zero;
        const int end = std::min(n, k + 64);
        for (; k + 4 <= end; k += 4) {
            s0 = _mm_add_ps(s0, splat<Stride>(out, samples.pixel(k), samples.weight(k)));
            s1 = _mm_add_ps(s1, splat<Stride>(out, samples.pixel(k + 1), samples.weight(k + 1)));
            s2 = _mm_add_ps(s2, splat<Stride>(out, samples.pixel(k + 2), samples.weight(k + 2)));
            s3 = _mm_add_ps(s3, splat<Stride>(out, samples.pixel(k + 3), samples.weight(k + 3)));
        }
        for (; k < end; ++k)
            s0 = _mm_add_ps(s0, splat<Stride>(out, samples.pixel(k), samples.weight(k)));
        addSquares(out, s0, s1, s2, s3);
    }
}

}  // namespace mcvr
