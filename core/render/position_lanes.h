#pragma once
// Stored positions in AVX-512 vectors, one vector an axis, for the render
// loops' vector forms (pixel indices, sample weights): eight samples as
// doubles, or sixteen unorm16 samples as floats (exact, since every 16-bit
// value is a float). Only functions compiled for MCVR_TARGET_AVX512DQ may
// call them.

#include <immintrin.h>

#include <cstdint>

#include "core/sampling/vector_x8.h"

namespace mcvr::lanes {

MCVR_X8_WARNINGS_OFF

/// Eight samples' coordinates as doubles.
struct Lanes8 {
    __m512d a, b, c;
};

/// One row over eight samples in the order of the scalar loops, ((m0 a +
/// m1 b) + m2 c) + m3, each product and sum rounded once.
MCVR_TARGET_AVX512DQ inline __m512d rowDouble(const double* m, __m512d a, __m512d b, __m512d c) {
    const __m512d r = x8::add(x8::mul(x8::splat(m[0]), a), x8::mul(x8::splat(m[1]), b));
    return x8::add(x8::add(r, x8::mul(x8::splat(m[2]), c)), x8::splat(m[3]));
}

MCVR_TARGET_AVX512DQ inline __m512d rowDouble(const double* m, const Lanes8& p) {
    return rowDouble(m, p.a, p.b, p.c);
}

MCVR_TARGET_AVX512DQ inline __m512d wordsToDouble(__m128i words) {
    return _mm512_cvtepi32_pd(_mm256_cvtepu16_epi32(words));
}

/// The first `lanes` (1 to 8) samples at q; lanes past them are zero.
MCVR_TARGET_AVX512DQ inline Lanes8 load8(const uint16_t* q, int lanes) {
    alignas(64) static constexpr int16_t kColumns[32] = {
        0, 3, 6, 9, 12, 15, 18, 21, 1, 4, 7, 10, 13, 16, 19, 22, 2, 5, 8, 11, 14, 17, 20, 23};
    const __m512i xyz = _mm512_permutexvar_epi16(
        _mm512_load_si512(kColumns), _mm512_maskz_loadu_epi16((1u << (3 * lanes)) - 1, q));
    return {wordsToDouble(_mm512_castsi512_si128(xyz)),
            wordsToDouble(_mm512_extracti32x4_epi32(xyz, 1)),
            wordsToDouble(_mm512_extracti32x4_epi32(xyz, 2))};
}

MCVR_TARGET_AVX512DQ inline __m512d floatColumn(__m512 lo, __m512 hi, const int32_t* order) {
    return _mm512_cvtps_pd(
        _mm512_castps512_ps256(_mm512_permutex2var_ps(lo, _mm512_load_si512(order), hi)));
}

MCVR_TARGET_AVX512DQ inline Lanes8 load8(const float* q, int lanes) {
    alignas(64) static constexpr int32_t kA[16] = {0, 3, 6, 9, 12, 15, 18, 21};
    alignas(64) static constexpr int32_t kB[16] = {1, 4, 7, 10, 13, 16, 19, 22};
    alignas(64) static constexpr int32_t kC[16] = {2, 5, 8, 11, 14, 17, 20, 23};
    const unsigned words = 3u * unsigned(lanes);
    const __m512 lo = _mm512_maskz_loadu_ps(__mmask16(words >= 16 ? 0xffff : (1u << words) - 1), q);
    const __m512 hi =
        _mm512_maskz_loadu_ps(__mmask16(words > 16 ? (1u << (words - 16)) - 1 : 0), q + 16);
    return {floatColumn(lo, hi, kA), floatColumn(lo, hi, kB), floatColumn(lo, hi, kC)};
}

/// Sixteen unorm16 samples' coordinates as floats.
struct Lanes16 {
    __m512 a, b, c;
};

// Word 2 i of each order is the word of sample i's coordinate among the 48
// words of 16 samples; the odd words are zeroed, which makes 32-bit lanes.
alignas(64) inline constexpr int16_t kWordsA[32] = {0,  0,  3,  0,  6,  0,  9,  0,  12, 0,  15,
                                                    0,  18, 0,  21, 0,  24, 0,  27, 0,  30, 0,
                                                    33, 0,  36, 0,  39, 0,  42, 0,  45, 0};
alignas(64) inline constexpr int16_t kWordsB[32] = {1,  0,  4,  0,  7,  0,  10, 0,  13, 0,  16,
                                                    0,  19, 0,  22, 0,  25, 0,  28, 0,  31, 0,
                                                    34, 0,  37, 0,  40, 0,  43, 0,  46, 0};
alignas(64) inline constexpr int16_t kWordsC[32] = {2,  0,  5,  0,  8,  0,  11, 0,  14, 0,  17,
                                                    0,  20, 0,  23, 0,  26, 0,  29, 0,  32, 0,
                                                    35, 0,  38, 0,  41, 0,  44, 0,  47, 0};

MCVR_TARGET_AVX512DQ inline __m512 wordColumn(__m512i lo, __m512i hi, const int16_t* order) {
    constexpr __mmask32 kEven = 0x55555555u;
    return _mm512_cvtepi32_ps(
        _mm512_maskz_permutex2var_epi16(kEven, lo, _mm512_load_si512(order), hi));
}

/// The samples whose 48 words are the 32 of lo and the first 16 of hi.
MCVR_TARGET_AVX512DQ inline Lanes16 columns16(__m512i lo, __m512i hi) {
    return {wordColumn(lo, hi, kWordsA), wordColumn(lo, hi, kWordsB), wordColumn(lo, hi, kWordsC)};
}

/// Sixteen samples at q.
MCVR_TARGET_AVX512DQ inline Lanes16 load16(const uint16_t* q) {
    return columns16(
        _mm512_loadu_si512(q),
        _mm512_castsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + 32))));
}

/// The first `lanes` (1 to 16) samples at q; lanes past them are zero.
MCVR_TARGET_AVX512DQ inline Lanes16 load16(const uint16_t* q, int lanes) {
    const unsigned words = 3u * unsigned(lanes);
    const __mmask32 lo = words >= 32 ? ~0u : (1u << words) - 1;
    const __mmask16 hi = __mmask16(words > 32 ? (1u << (words - 32)) - 1 : 0);
    return columns16(_mm512_maskz_loadu_epi16(lo, q),
                     _mm512_castsi256_si512(_mm256_maskz_loadu_epi16(hi, q + 32)));
}

MCVR_X8_WARNINGS_ON

}  // namespace mcvr::lanes
