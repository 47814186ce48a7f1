#include "core/sampling/monte_carlo_x8.h"

#include <immintrin.h>

#include <algorithm>
#include <cassert>

#include "core/sampling/counter_rng_x8.h"
#include "core/sampling/vector_x8.h"
#include "core/util/cpu_features.h"

MCVR_X8_WARNINGS_OFF

namespace mcvr {
namespace {

#define MCVR_V MCVR_TARGET_AVX512DQ

using namespace x8;

// Two steps of SlabCdf's search in the lanes of `live`, whose entries are
// read at once: the cumulative masses do not decrease, so the second is
// taken only where the first is. `more` marks the lanes that took both and
// may have further to go.
MCVR_V inline __m512i twoSteps(const CdfView& cdf, __m512i i, __m512d t, __mmask8 live,
                               __mmask8* more) {
    const __m512i last = splat64(cdf.entries - 1), one = splat64(1);
    const __m512i next = _mm512_min_epu64(_mm512_add_epi64(i, one), last);
    const __m512d cum0 = _mm512_i64gather_pd(i, cdf.cum, 8);
    const __m512d cum1 = _mm512_i64gather_pd(next, cdf.cum, 8);
    const __mmask8 first =
        live & _mm512_cmplt_epu64_mask(i, last) & _mm512_cmp_pd_mask(cum0, t, _CMP_LE_OQ);
    *more = first & _mm512_cmplt_epu64_mask(next, last) & _mm512_cmp_pd_mask(cum1, t, _CMP_LE_OQ);
    return _mm512_mask_add_epi64(_mm512_mask_add_epi64(i, first, i, one), *more, next, one);
}

// The guide's candidate entry for each target t, and in `target` what the
// search walks to from it: the larger of t and the start of t's cell, as
// SlabCdf::guess. Where the cell's start is NaN (no mass to scale by), the
// maximum's second operand, t, is taken.
MCVR_V inline __m512i guess(const CdfView& cdf, __m512d t, __m512d* target) {
    const __m512d g = mul(sub(t, splat(cdf.lo)), splat(cdf.guideScale));
    const __m512d c =
        _mm512_min_pd(_mm512_max_pd(g, _mm512_setzero_pd()), splat(double(cdf.guideSize - 1)));
    const __m512i cell = _mm512_cvttpd_epu64(c);
    const __m512d start =
        add(splat(cdf.lo), _mm512_div_pd(_mm512_cvtepu64_pd(cell), splat(cdf.guideScale)));
    *target = _mm512_max_pd(start, t);
    const __m512i entry = _mm512_srli_epi64(cell, unsigned(cdf.guideShift));
    return _mm512_cvtepu32_epi64(_mm512_i64gather_epi32(entry, cdf.guide, 4));
}

// CounterRng::toUnit21x3: field a of the 64 bits as a uniform in (0, 1).
MCVR_V inline __m512d unit21(__m512i bits, int a) {
    const __m512i f =
        _mm512_and_si512(_mm512_srli_epi64(bits, unsigned(21 * a)), splat64(0x1fffff));
    return mul(add(_mm512_cvtepu64_pd(f), splat(0.5)), splat(0x1.0p-21));
}

// The vectors of one call, each stage for all of them before the next as
// in the scalar placeRun: a stage's gathers wait for the cache, and the
// vectors' waits overlap.
constexpr int kVectors = kVectorRun / 8;

// The position of sample k, from the voxel v of the slab that holds it.
template <KernelType K>
MCVR_V void position(const CounterRng& rng, const SlabFrame& frame, __m512i k, __m512i v,
                     uint16_t (&axis)[3][8]) {
    constexpr int order = K == KernelType::Box ? 1 : (K == KernelType::Tent ? 2 : 4);
    const __m512i row = quotient(v, frame.nx), slice = quotient(row, frame.ny);
    const __m512d centre[3] = {
        _mm512_cvtepi64_pd(_mm512_sub_epi64(v, _mm512_mullo_epi64(row, splat64(frame.nx)))),
        _mm512_cvtepi64_pd(_mm512_sub_epi64(row, _mm512_mullo_epi64(slice, splat64(frame.ny)))),
        _mm512_cvtepi64_pd(_mm512_add_epi64(slice, splat64(uint64_t(frame.z0))))};
    __m512i bits[order];
    for (int h = 0; h < order; ++h) bits[h] = bitsX8(rng, k, uint64_t(1 + h));
    for (int a = 0; a < 3; ++a) {
        __m512d sum = unit21(bits[0], a);
        for (int h = 1; h < order; ++h) sum = add(sum, unit21(bits[h], a));
        const __m512d u = add(centre[a], sub(sum, splat(0.5 * order)));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(axis[a]),
                         quantize(u, frame.frameLo[a], frame.inverseExtent[a]));
    }
}

template <KernelType K>
MCVR_V void placeLanes(const CounterRng& rng, double total, const CdfView& cdf,
                       const SlabFrame& frame, const uint32_t* ks, int n, uint16_t* q) {
    __m512i k[kVectors], i[kVectors];
    __m512d t[kVectors];
    for (int v = 0; v < kVectors; ++v) {
        const int lanes = std::clamp(n - 8 * v, 0, 8);
        k[v] = _mm512_cvtepu32_epi64(
            _mm256_maskz_loadu_epi32(__mmask8((1u << lanes) - 1), ks + 8 * v));
        const __m512i r = _mm512_srli_epi64(bitsX8(rng, k[v], 0), 11);
        t[v] = mul(mul(_mm512_cvtepu64_pd(r), splat(0x1.0p-53)), splat(total));
    }
    __m512d target[kVectors];
    for (int v = 0; v < kVectors; ++v) i[v] = guess(cdf, t[v], &target[v]);
    // The two entries after the guide's candidate checked at once; then two
    // more at a time for the lanes that took both, in all vectors together,
    // so that the waits of the vectors' gathers overlap.
    __mmask8 more[kVectors];
    for (int v = 0; v < kVectors; ++v) i[v] = twoSteps(cdf, i[v], target[v], 0xff, &more[v]);
    for (bool any = true; any;) {
        any = false;
        for (int v = 0; v < kVectors; ++v)
            if (more[v]) {
                i[v] = twoSteps(cdf, i[v], target[v], more[v], &more[v]);
                any = true;
            }
    }
    for (int v = 0; v < kVectors && 8 * v < n; ++v) {
        const __m512i voxel = _mm512_cvtepu32_epi64(_mm512_i64gather_epi32(i[v], cdf.voxel, 4));
        uint16_t axis[3][8];
        position<K>(rng, frame, k[v], voxel, axis);
        for (int l = 0; l < std::min(8, n - 8 * v); ++l)
            for (int a = 0; a < 3; ++a) q[3 * (8 * v + l) + a] = axis[a][l];
    }
}

// A table of up to 16 values per slab, held in two registers and read
// with one permute: the plans are small, and a gather from memory costs
// far more.
struct SlabTable {
    __m512i lo, hi;
    template <class T>
    MCVR_V SlabTable(const T* values, int n, T pad) {
        alignas(64) T v[kBucketX8Slabs];
        for (int s = 0; s < kBucketX8Slabs; ++s) v[s] = s < n ? values[s] : pad;
        lo = _mm512_load_si512(v);
        hi = _mm512_load_si512(v + 8);
    }
    MCVR_V __m512i at(__m512i s) const { return _mm512_permutex2var_epi64(lo, s, hi); }
    MCVR_V __m512d atDouble(__m512i s) const { return _mm512_castsi512_pd(at(s)); }
};

// BucketOrder::bucketOf for eight samples at a time.
MCVR_V void bucketLanes(const CounterRng& rng, double total, const BucketPlan& plan, uint64_t first,
                        int n, uint16_t* bucket) {
    uint64_t last[kBucketX8Slabs];  // each slab's last bucket, less its first
    for (int s = 0; s < plan.slabs; ++s) last[s] = plan.first[s + 1] - plan.first[s] - 1;
    const SlabTable before(plan.before, plan.slabs, 0.0), scale(plan.scale, plan.slabs, 0.0);
    const SlabTable firstOf(plan.first, plan.slabs, uint64_t(0)),
        lastOf(last, plan.slabs, uint64_t(0));
    const __m512i lane = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
    for (int b = 0; b < n; b += 8) {
        const __m512i k = _mm512_add_epi64(lane, splat64(first + uint64_t(b)));
        const __m512i r = _mm512_srli_epi64(bitsX8(rng, k, 0), 11);
        const __m512d t = mul(mul(_mm512_cvtepu64_pd(r), splat(0x1.0p-53)), splat(total));
        // The slab is the number of inner boundaries at or below t.
        __m512i s = _mm512_setzero_si512();
        for (int j = 1; j < plan.slabs; ++j)
            s = _mm512_mask_add_epi64(s, _mm512_cmp_pd_mask(splat(plan.before[j]), t, _CMP_LE_OQ),
                                      s, splat64(1));
        const __m512d offset = sub(t, before.atDouble(s));
        const __m512i in = _mm512_cvttpd_epu64(mul(offset, scale.atDouble(s)));
        const __m512i b16 = _mm512_add_epi64(firstOf.at(s), _mm512_min_epu64(in, lastOf.at(s)));
        _mm_mask_storeu_epi16(bucket + b, __mmask8((1u << std::min(8, n - b)) - 1),
                              _mm512_cvtepi64_epi16(b16));
    }
}

#undef MCVR_V

}  // namespace

bool hasMonteCarloX8() {
    return hasAvx512Dq();
}

void bucketsX8(const CounterRng& rng, double total, const BucketPlan& plan, uint64_t first, int n,
               uint16_t* bucket) {
    assert(plan.slabs >= 1 && plan.slabs <= kBucketX8Slabs);
    bucketLanes(rng, total, plan, first, n, bucket);
    clearUpperVectorState();
}

template <KernelType K>
void placeX8(const CounterRng& rng, double total, const CdfView& cdf, const SlabFrame& frame,
             const uint32_t* k, int n, uint16_t* q) {
    placeLanes<K>(rng, total, cdf, frame, k, n, q);
    clearUpperVectorState();
}

template void placeX8<KernelType::Box>(const CounterRng&, double, const CdfView&, const SlabFrame&,
                                       const uint32_t*, int, uint16_t*);
template void placeX8<KernelType::Tent>(const CounterRng&, double, const CdfView&, const SlabFrame&,
                                        const uint32_t*, int, uint16_t*);
template void placeX8<KernelType::BSpline>(const CounterRng&, double, const CdfView&,
                                           const SlabFrame&, const uint32_t*, int, uint16_t*);

}  // namespace mcvr

MCVR_X8_WARNINGS_ON
