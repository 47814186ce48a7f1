#pragma once
// Small AVX-512 helpers (F, BW, DQ, VL: hasAvx512Dq()) shared by the
// samplers' vector loops, which must give the bits of their scalar forms.
// Only functions compiled for these instructions may call them.

#include <immintrin.h>

#include <cstdint>

#define MCVR_TARGET_AVX512DQ __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl")))

// GCC 12 warns that its AVX-512 intrinsics read the undefined vector they
// start from, which the instructions never do: files of vector loops put
// their code between these two.
#define MCVR_X8_WARNINGS_OFF                                                                   \
    _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"") \
        _Pragma("GCC diagnostic ignored \"-Wuninitialized\"")
#define MCVR_X8_WARNINGS_ON _Pragma("GCC diagnostic pop")

namespace mcvr::x8 {

// Each product, quotient and sum rounded once, as in the scalar loops: the
// compiler may fuse a plain multiply and add into one FMA, which the
// baseline build of the scalar loops does not have, and the bits would
// differ.
inline constexpr int kNearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;

MCVR_TARGET_AVX512DQ inline __m512d mul(__m512d a, __m512d b) {
    return _mm512_mul_round_pd(a, b, kNearest);
}
MCVR_TARGET_AVX512DQ inline __m512d add(__m512d a, __m512d b) {
    return _mm512_add_round_pd(a, b, kNearest);
}
MCVR_TARGET_AVX512DQ inline __m512d sub(__m512d a, __m512d b) {
    return _mm512_sub_round_pd(a, b, kNearest);
}
MCVR_TARGET_AVX512DQ inline __m512d div(__m512d a, __m512d b) {
    return _mm512_div_round_pd(a, b, kNearest);
}
MCVR_TARGET_AVX512DQ inline __m512d splat(double d) {
    return _mm512_set1_pd(d);
}
MCVR_TARGET_AVX512DQ inline __m512i splat64(uint64_t v) {
    return _mm512_set1_epi64(int64_t(v));
}

/// v / d for v, d < 2^32: the quotient in double is off by at most one, and
/// the remainder says which way.
MCVR_TARGET_AVX512DQ inline __m512i quotient(__m512i v, uint32_t d) {
    __m512i q = _mm512_cvttpd_epu64(_mm512_mul_pd(_mm512_cvtepu64_pd(v), splat(1.0 / d)));
    const __m512i r = _mm512_sub_epi64(v, _mm512_mullo_epi64(q, splat64(d))), one = splat64(1);
    q = _mm512_mask_sub_epi64(q, _mm512_cmplt_epi64_mask(r, _mm512_setzero_si512()), q, one);
    return _mm512_mask_add_epi64(q, _mm512_cmpge_epi64_mask(r, splat64(d)), q, one);
}

/// PointCloud::set's quantization to 16 bits of a coordinate u (voxel
/// indices) on an axis whose frame starts at lo.
MCVR_TARGET_AVX512DQ inline __m128i quantize(__m512d u, double lo, double inverseExtent) {
    const __m512d q =
        add(mul(mul(sub(u, splat(lo)), splat(inverseExtent)), splat(65535.0)), splat(0.5));
    const __mmask8 inside = _mm512_cmp_pd_mask(q, splat(1.0), _CMP_GE_OQ);
    const __mmask8 below = _mm512_cmp_pd_mask(q, splat(65535.0), _CMP_LT_OQ);
    const __m512d r = _mm512_maskz_mov_pd(inside, _mm512_mask_blend_pd(below, splat(65535.0), q));
    return _mm512_cvtepi64_epi16(_mm512_cvttpd_epu64(r));
}

}  // namespace mcvr::x8
