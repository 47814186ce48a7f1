#include "core/sampling/cdf_entries_x8.h"

#include <immintrin.h>

#include <bit>
#include <cmath>

#include "core/sampling/vector_x8.h"
#include "core/util/cpu_features.h"

MCVR_X8_WARNINGS_OFF

namespace mcvr {
namespace {

#define MCVR_V MCVR_TARGET_AVX512DQ

using namespace x8;

// The mask of the first n of sixteen lanes.
MCVR_V inline __mmask16 firstLanes(int64_t n) {
    return n >= 16 ? __mmask16(0xffff) : __mmask16((1u << n) - 1);
}

// Inclusive prefix sums of eight doubles: exact, and so in any order, for
// whole numbers whose sums stay below 2^53.
MCVR_V inline __m512d prefixSums(__m512d x) {
    const __m512i by1 = _mm512_set_epi64(6, 5, 4, 3, 2, 1, 0, 0);
    const __m512i by2 = _mm512_set_epi64(5, 4, 3, 2, 1, 0, 0, 0);
    const __m512i by4 = _mm512_set_epi64(3, 2, 1, 0, 0, 0, 0, 0);
    x = add(x, _mm512_maskz_permutexvar_pd(0xfe, by1, x));
    x = add(x, _mm512_maskz_permutexvar_pd(0xfc, by2, x));
    return add(x, _mm512_maskz_permutexvar_pd(0xf0, by4, x));
}

MCVR_V SliceFill fillLanes(const float* p, int64_t n) {
    SliceFill fill;
    __mmask16 fraction = 0;
    for (int64_t v = 0; v < n; v += 16) {
        const __mmask16 live = firstLanes(n - v);
        const __m512 x = _mm512_maskz_loadu_ps(live, p + v);
        const __m512 whole = _mm512_roundscale_ps(x, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
        fraction |= _mm512_mask_cmp_ps_mask(live, x, whole, _CMP_NEQ_UQ);
        fill.positive += uint64_t(std::popcount(
            unsigned(_mm512_mask_cmp_ps_mask(live, x, _mm512_setzero_ps(), _CMP_GT_OQ))));
    }
    fill.whole = fraction == 0;
    return fill;
}

MCVR_V uint64_t entryLanes(const float* p, int64_t n, double start, uint32_t first, double* cum,
                           uint32_t* voxel) {
    uint64_t e = 0;
    // The running sum in every lane, carried in a register: reading it back
    // from the masked stores would wait for them.
    __m512d run = _mm512_set1_pd(start);
    __m512i index =
        _mm512_add_epi32(_mm512_set1_epi32(int(first)),
                         _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0));
    for (int64_t v = 0; v < n; v += 16, index = _mm512_add_epi32(index, _mm512_set1_epi32(16))) {
        const __mmask16 live = firstLanes(n - v);
        const __m512 x = _mm512_maskz_loadu_ps(live, p + v);
        const __mmask16 positive =
            _mm512_mask_cmp_ps_mask(live, x, _mm512_setzero_ps(), _CMP_GT_OQ);
        if (!positive) continue;
        const int count = std::popcount(unsigned(positive));
        const __m512 packed = _mm512_maskz_compress_ps(positive, x);
        _mm512_mask_storeu_epi32(voxel + e, firstLanes(count),
                                 _mm512_maskz_compress_epi32(positive, index));
        const __m512d low = add(prefixSums(_mm512_cvtps_pd(_mm512_castps512_ps256(packed))), run);
        _mm512_mask_storeu_pd(cum + e, __mmask8(firstLanes(count)), low);
        if (count <= 8) {
            run = _mm512_permutexvar_pd(_mm512_set1_epi64(count - 1), low);
        } else {
            const __m256 upper =
                _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(packed), 1));
            const __m512d high = add(prefixSums(_mm512_cvtps_pd(upper)),
                                     _mm512_permutexvar_pd(_mm512_set1_epi64(7), low));
            _mm512_mask_storeu_pd(cum + e + 8, __mmask8(firstLanes(count - 8)), high);
            run = _mm512_permutexvar_pd(_mm512_set1_epi64(count - 9), high);
        }
        e += uint64_t(count);
    }
    return e;
}

#undef MCVR_V

}  // namespace

bool cdfSumsExact(bool whole, double base, double end) {
    return whole && base == std::trunc(base) && end < 0x1p52;
}

SliceFill sliceFillX8(const float* p, int64_t n) {
    const SliceFill fill = fillLanes(p, n);
    clearUpperVectorState();
    return fill;
}

uint64_t cdfEntriesX8(const float* p, int64_t n, double start, uint32_t first, double* cum,
                      uint32_t* voxel) {
    const uint64_t entries = entryLanes(p, n, start, first, cum, voxel);
    clearUpperVectorState();
    return entries;
}

}  // namespace mcvr

MCVR_X8_WARNINGS_ON
