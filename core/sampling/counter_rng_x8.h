#pragma once
// CounterRng for eight counters at once, for the loops that have an AVX-512
// form (F, BW, DQ, VL: hasAvx512Dq()). The numbers are the bits of the scalar
// CounterRng; only callers compiled for these instructions may use them.

#include <cstdint>

#include "core/sampling/counter_rng.h"
#include "core/sampling/vector_x8.h"

namespace mcvr {

/// CounterRng::mix in each 64-bit lane.
MCVR_TARGET_AVX512DQ inline __m512i mixX8(__m512i z) {
    z = _mm512_xor_si512(z, _mm512_srli_epi64(z, 30));
    z = _mm512_mullo_epi64(z, _mm512_set1_epi64(int64_t(CounterRng::kMix1)));
    z = _mm512_xor_si512(z, _mm512_srli_epi64(z, 27));
    z = _mm512_mullo_epi64(z, _mm512_set1_epi64(int64_t(CounterRng::kMix2)));
    return _mm512_xor_si512(z, _mm512_srli_epi64(z, 31));
}

/// rng.bits(k, s) for the eight sample indices k.
MCVR_TARGET_AVX512DQ inline __m512i bitsX8(const CounterRng& rng, __m512i k, uint64_t s) {
    constexpr uint64_t step = CounterRng::kStreams * CounterRng::kGolden;
    const __m512i counter =
        _mm512_add_epi64(_mm512_mullo_epi64(k, _mm512_set1_epi64(int64_t(step))),
                         _mm512_set1_epi64(int64_t(rng.counter(0, s))));
    return mixX8(counter);
}

}  // namespace mcvr
