#include "core/sampling/conditional_x8.h"

#include <algorithm>
#include <array>
#include <bit>

#include "core/sampling/radical_inverse.h"
#include "core/sampling/vector_x8.h"
#include "core/util/cpu_features.h"

MCVR_X8_WARNINGS_OFF

namespace mcvr {
namespace {

#define MCVR_V MCVR_TARGET_AVX512DQ

using namespace x8;

constexpr int kVectors = kSweepX8Lanes / 8;

MCVR_V inline __mmask8 laneMask(int n, int v) {
    return __mmask8((1u << std::clamp(n - 8 * v, 0, 8)) - 1);
}

// The vectors that n <= kSweepX8Lanes lanes fill.
inline int vectorsFor(int n) {
    return std::clamp((n + 7) / 8, 0, kVectors);
}

// Byte tables of reverseBitsX8, repeated in each 128-bit lane for the
// byte shuffle: the byte order of a reversed quadword, and each nibble's
// bits reversed.
constexpr std::array<uint8_t, 64> kReversedBytes = [] {
    std::array<uint8_t, 64> t{};
    for (int i = 0; i < 64; ++i) t[size_t(i)] = uint8_t((i & ~7) + 7 - (i & 7));
    return t;
}();
constexpr std::array<uint8_t, 64> kReversedNibbles = [] {
    std::array<uint8_t, 64> t{};
    for (int i = 0; i < 64; ++i) {
        const int v = i & 15;
        t[size_t(i)] = uint8_t((v & 1) << 3 | (v & 2) << 1 | (v & 4) >> 1 | (v & 8) >> 3);
    }
    return t;
}();

// reverseBits(k, m) in each lane.
MCVR_V __m512i reverseBitsX8(__m512i k, int m) {
    if (m == 0) return _mm512_setzero_si512();
    const __m512i nibbles = _mm512_loadu_si512(kReversedNibbles.data());
    const __m512i low = _mm512_set1_epi8(0x0f);
    k = _mm512_shuffle_epi8(k, _mm512_loadu_si512(kReversedBytes.data()));
    const __m512i lo = _mm512_shuffle_epi8(nibbles, _mm512_and_si512(k, low));
    const __m512i hi = _mm512_shuffle_epi8(nibbles, _mm512_and_si512(_mm512_srli_epi16(k, 4), low));
    k = _mm512_or_si512(_mm512_slli_epi16(lo, 4), hi);
    return _mm512_srli_epi64(k, unsigned(64 - m));
}

// The digit-table radical inverse (radical_inverse.cpp) of each k < 2^32,
// with the digits split off in doubles: k / size rounded up from a
// reciprocal rounded up lies within 2^-30 above the exact quotient, which
// is at least 1 / size below the next integer unless exact, so its floor is
// the integer quotient, and the remainder follows exactly. A lane whose
// digits have run out adds the table's zero, which leaves its sum as it is.
MCVR_V __m512d radicalInverseX8(const DigitTableView& table, __m512i k) {
    constexpr int kUp = _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC;
    const double size = double(table.size), blockScale = 1.0 / size;
    const __m512d reciprocal =
        splat(std::bit_cast<double>(std::bit_cast<uint64_t>(1.0 / size) + 1));
    __m512d rest = _mm512_cvtepu64_pd(k), value = _mm512_setzero_pd();
    double scale = 1.0;
    for (__mmask8 more = _mm512_cmp_pd_mask(rest, _mm512_setzero_pd(), _CMP_GT_OQ); more;
         more = _mm512_cmp_pd_mask(rest, _mm512_setzero_pd(), _CMP_GT_OQ)) {
        const __m512d q = _mm512_roundscale_pd(_mm512_mul_round_pd(rest, reciprocal, kUp),
                                               _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        const __m512i digit = _mm512_cvttpd_epi64(sub(rest, mul(q, splat(size))));
        const __m512d entry =
            _mm512_mask_i64gather_pd(_mm512_setzero_pd(), more, digit, table.values, 8);
        value = add(value, mul(entry, splat(scale)));
        rest = q;
        scale *= blockScale;
    }
    return value;
}

// ConditionalSampler::unit.
MCVR_V inline __m512d unit(__m512d u) {
    return _mm512_min_pd(u, splat(1.0 - 0x1.0p-53));
}

// massTarget: u * total, or the double below the total where that rounds up to it.
MCVR_V inline __m512d massTargetX8(__m512d u, __m512d total) {
    const __m512d t = mul(u, total);
    const __m512d below =
        _mm512_castsi512_pd(_mm512_sub_epi64(_mm512_castpd_si512(total), splat64(1)));
    return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(t, total, _CMP_LT_OQ), below, t);
}

// kernelTaps(...).w for offsets t across a piece.
template <KernelType K>
MCVR_V void tapWeights(__m512d t, __m512d* w) {
    const __m512d one = splat(1.0), six = splat(6.0);
    if constexpr (K == KernelType::Box) {
        w[0] = one;
    } else if constexpr (K == KernelType::Tent) {
        w[0] = sub(one, t);
        w[1] = t;
    } else {
        const __m512d s = sub(one, t), t2 = mul(t, t), t3 = mul(t2, t);
        const __m512d three = splat(3.0);
        w[0] = div(mul(mul(s, s), s), six);
        w[1] = div(add(sub(mul(three, t3), mul(six, t2)), splat(4.0)), six);
        w[2] = div(add(add(add(mul(splat(-3.0), t3), mul(three, t2)), mul(three, t)), one), six);
        w[3] = div(t3, six);
    }
}

// cdfFromWindow.
template <KernelType K>
MCVR_V inline __m512d cdfOf(const __m512d* v) {
    if constexpr (K == KernelType::Box) {
        return v[0];
    } else if constexpr (K == KernelType::Tent) {
        return mul(splat(0.5), add(v[0], v[1]));
    } else {
        return mul(add(add(v[0], mul(splat(11.0), add(v[1], v[2]))), v[3]), splat(1.0 / 24.0));
    }
}

// The B-spline's solve, compiled apart for the baseline processor as the
// scalar sweeps are: inlined here, its products and sums could be fused
// into FMAs, and the bits would differ.
[[gnu::noinline]] double solveBSpline(const double* v, double t) {
    return solveInWindow<KernelType::BSpline>(v, 0, t).tau;
}

// solveInWindow's offset for a window v that holds t, in the lanes of `live`.
template <KernelType K>
MCVR_V __m512d solveTau(const __m512d* v, __m512d t, __mmask8 live) {
    const __m512d zero = _mm512_setzero_pd(), one = splat(1.0);
    const __m512d delta = sub(t, cdfOf<K>(v));
    __m512d tau;
    if constexpr (K == KernelType::Box) {
        tau = div(delta, sub(v[1], v[0]));
    } else if constexpr (K == KernelType::Tent) {
        const __m512d a = sub(v[1], v[0]), b = sub(v[2], v[1]);
        const __m512d disc =
            _mm512_max_pd(add(mul(a, a), mul(mul(splat(2.0), sub(b, a)), delta)), zero);
        tau = div(mul(splat(2.0), delta), add(a, _mm512_sqrt_round_pd(disc, kNearest)));
    } else {
        // The quartic's safeguarded Newton iteration, lane by lane.
        double vs[kSolveWidth<K>][8], ts[8], out[8] = {};
        for (int i = 0; i < kSolveWidth<K>; ++i) _mm512_storeu_pd(vs[i], v[i]);
        _mm512_storeu_pd(ts, t);
        for (int l = 0; l < 8; ++l)
            if (live >> l & 1) {
                double w[kSolveWidth<K>];
                for (int i = 0; i < kSolveWidth<K>; ++i) w[i] = vs[i][l];
                out[l] = solveBSpline(w, ts[l]);
            }
        return _mm512_loadu_pd(out);
    }
    tau = _mm512_mask_mov_pd(tau, _mm512_cmp_pd_mask(tau, zero, _CMP_LT_OQ), zero);
    tau = _mm512_mask_mov_pd(tau, _mm512_cmp_pd_mask(one, tau, _CMP_LT_OQ), one);
    return _mm512_mask_mov_pd(tau, _mm512_cmp_pd_mask(delta, zero, _CMP_LE_OQ), zero);
}

// Eight inversions of series that mix the same T rows with their own
// weights: each one's target mass, the guide cell of its fraction, and
// the piece found.
template <int T>
struct Inversions {
    __m512d w[T];
    __m512d t;
    __m512i cell, piece;
    __mmask8 live;
};

// The lanes' targets (a lane whose series has no mass leaves `live`) and
// the guide cells of their fractions u, as Lanes::bracket.
template <KernelType K, int T>
MCVR_V void start(const SweepRows<T>& rows, __m512d u, Inversions<T>& s) {
    using Window = CdfWindow<K>;
    __m512d v[Window::kWidth];
    for (int e = 0; e < Window::kWidth; ++e) v[e] = _mm512_setzero_pd();
    for (int a = 0; a < T; ++a)
        for (int e = 0; e < Window::kWidth; ++e)
            v[e] = add(v[e], mul(s.w[a], splat(rows.ends[a][e])));
    const __m512d total = cdfOf<K>(v);
    s.live &= _mm512_cmp_pd_mask(total, _mm512_setzero_pd(), _CMP_GT_OQ);
    s.t = massTargetX8(u, total);
    s.cell = _mm512_min_epi64(_mm512_cvttpd_epi64(mul(u, splat(double(rows.cells)))),
                              splat64(uint64_t(rows.cells - 1)));
}

// The pieces that one scan step covers.
constexpr int kScanWidth = 8;

// One inversion's search is a scan of its range [lo, lo + len) a vector of
// pieces at a time, instead of findPiece's bisection: G(m) is computed term
// by term as there, for eight consecutive m from contiguous loads of each
// row, and since G does not decrease, the piece the scan finds, the last
// one with G(m) <= t, is the one the bisection finds. Each step after the
// first starts at the last piece of the one before, which is known to
// qualify.
//
// One step: the bits of the pieces m0 .. m0 + range - 1 (range <= 8) with
// G(m) <= t, and in s[0], s[1] the mixture's prefixes S(m0 - kBack + i),
// i < 16, that the step read.
template <KernelType K, int T>
MCVR_V __mmask8 scanStep(const SweepRows<T>& rows, const __m512d* weight, __m512d target,
                         int64_t m0, int range, __m512d* s) {
    using Window = CdfWindow<K>;
    // Loads stop where the scalar reads stop: the last window's end.
    const int64_t base = m0 - Window::kBack;
    const int valid =
        int(std::clamp<int64_t>(rows.end - Window::kBack + Window::kWidth - base, 0, 16));
    const __mmask8 lower = __mmask8((1u << std::min(valid, 8)) - 1);
    const __mmask8 upper = __mmask8((1u << std::max(valid - 8, 0)) - 1);
    s[0] = _mm512_setzero_pd();
    s[1] = _mm512_setzero_pd();
    for (int a = 0; a < T; ++a) {
        s[0] = add(s[0], mul(weight[a], _mm512_maskz_loadu_pd(lower, rows.rows[a] + base)));
        s[1] = add(s[1], mul(weight[a], _mm512_maskz_loadu_pd(upper, rows.rows[a] + base + 8)));
    }
    __m512d v[Window::kWidth];
    v[0] = s[0];
    const __m512i lo = _mm512_castpd_si512(s[0]), hi = _mm512_castpd_si512(s[1]);
    if constexpr (Window::kWidth > 1) v[1] = _mm512_castsi512_pd(_mm512_alignr_epi64(hi, lo, 1));
    if constexpr (Window::kWidth > 2) {
        v[2] = _mm512_castsi512_pd(_mm512_alignr_epi64(hi, lo, 2));
        v[3] = _mm512_castsi512_pd(_mm512_alignr_epi64(hi, lo, 3));
    }
    return _mm512_mask_cmp_pd_mask(__mmask8((1u << range) - 1), cdfOf<K>(v), target, _CMP_LE_OQ);
}

// The piece a step found when `count` of its pieces from m0 qualify, with
// its solve window stored; kFirst - 1 when none do (G(lo) > t: the guides
// were wrong). No branch: most scans end in their first step, and the
// lanes' scans overlap where nothing waits on a comparison.
template <KernelType K>
MCVR_V int64_t settle(int64_t m0, int count, const __m512d* s, double* window) {
    const __m512i at =
        _mm512_add_epi64(_mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0), splat64(uint64_t(count - 1)));
    _mm512_storeu_pd(window, _mm512_permutex2var_pd(s[0], at, s[1]));
    return count > 0 ? m0 + count - 1 : KernelPieces<K>::kFirst - 1;
}

// The rest of a scan whose first step found all its pieces qualify, from
// the last of them, m0.
template <KernelType K, int T>
MCVR_V int64_t scanOn(const SweepRows<T>& rows, const __m512d* weight, __m512d target, int64_t m0,
                      int64_t stop, double* window) {
    for (;; m0 += kScanWidth - 1) {
        __m512d s[2];
        const int range = int(std::min<int64_t>(kScanWidth, stop - m0));
        const int count = __builtin_popcount(scanStep<K, T>(rows, weight, target, m0, range, s));
        if (count < range || m0 + range >= stop) return settle<K>(m0, count, s, window);
    }
}

// From four rows' pairs interleaved by unpacking (columns c and c + 2 of
// rows 2k and 2k + 1 in pairs[k], the pieces `pick` selects), columns c and,
// when `second`, c + 2 whole.
MCVR_V inline void pairColumns(const __m512d* pairs, __m512i pick, __m512d* c, __m512d* c2,
                               bool second) {
    const __m512d a = _mm512_permutex2var_pd(pairs[0], pick, pairs[1]);
    const __m512d b = _mm512_permutex2var_pd(pairs[2], pick, pairs[3]);
    *c = _mm512_shuffle_f64x2(a, b, _MM_SHUFFLE(1, 0, 1, 0));
    if (second) *c2 = _mm512_shuffle_f64x2(a, b, _MM_SHUFFLE(3, 2, 3, 2));
}

// Columns 0 .. N - 1 of the 8 x 8 matrix of the lanes' solve windows (row l:
// lane l's window; zero for a lane not in `live`). The windows were just
// stored a vector at a time; whole loads of them can be taken from those
// stores, where gathers would wait for the stores to reach the cache.
template <int N>
MCVR_V void firstColumns(__mmask8 live, const double* windows, __m512d* v) {
    static_assert(N <= 6);
    __m512d w[8];
    for (int l = 0; l < 8; ++l)
        w[l] = _mm512_maskz_loadu_pd(__mmask8(-(live >> l & 1)), windows + 8 * l);
    __m512d even[4], odd[4];  // pairs of rows interleaved: columns 2c, and 2c + 1
    for (int k = 0; k < 4; ++k) {
        even[k] = _mm512_unpacklo_pd(w[2 * k], w[2 * k + 1]);
        odd[k] = _mm512_unpackhi_pd(w[2 * k], w[2 * k + 1]);
    }
    const __m512i low = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0);
    const __m512i high = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
    pairColumns(even, low, v, v + 2, N > 2);
    if constexpr (N > 1) pairColumns(odd, low, v + 1, v + 3, N > 3);
    if constexpr (N > 4) pairColumns(even, high, v + 4, v + 6, N > 6);
    if constexpr (N > 5) pairColumns(odd, high, v + 5, v + 7, N > 7);
}

// Lanes::finish for the lanes of `live`, whose pieces and solve windows
// (eight doubles a lane) the scans found: the offset across each piece,
// once the piece is checked to hold the target. Returns the lanes where it
// does not.
template <KernelType K>
MCVR_V __mmask8 finish(__mmask8 live, const double* windows, __m512d t, __m512d* tau) {
    __m512d v[kSolveWidth<K>];
    firstColumns<kSolveWidth<K>>(live, windows, v);
    const __mmask8 holds = _mm512_mask_cmp_pd_mask(live, cdfOf<K>(v), t, _CMP_LE_OQ) &
                           _mm512_cmp_pd_mask(t, cdfOf<K>(v + 1), _CMP_LT_OQ);
    *tau = solveTau<K>(v, t, holds);
    return __mmask8(live & ~holds);
}

// The inversions of s[0 .. n / 8], whose weights, lanes and fractions u
// are set: each lane's piece and offset across it, and the lanes for the
// scalar path.
template <KernelType K, int T>
MCVR_V uint32_t invert(const SweepRows<T>& rows, Inversions<T>* s, const __m512d* u, int n,
                       __m512d* tau) {
    const int count = vectorsFor(n);
    alignas(64) double w[T][kSweepX8Lanes], t[kSweepX8Lanes], windows[kSweepX8Lanes][8];
    alignas(64) int64_t cell[kSweepX8Lanes], piece[kSweepX8Lanes];
    uint32_t live = 0;
    for (int v = 0; v < count; ++v) {
        start<K, T>(rows, u[v], s[v]);
        for (int a = 0; a < T; ++a) _mm512_store_pd(w[a] + 8 * v, s[v].w[a]);
        _mm512_store_pd(t + 8 * v, s[v].t);
        _mm512_store_si512(cell + 8 * v, s[v].cell);
        live |= uint32_t(s[v].live) << (8 * v);
    }
    uint32_t longer = 0;  // lanes whose scans go on past their first step
    for (int l = 0; l < 8 * count; ++l) {
        piece[l] = KernelPieces<K>::kFirst;
        if (!(live >> l & 1)) continue;
        const PieceRange r = rows.ranges[cell[l]];
        __m512d weight[T], prefixes[2];
        for (int a = 0; a < T; ++a) weight[a] = splat(w[a][l]);
        const int range = std::min(kScanWidth, int(r.count));
        const int found =
            __builtin_popcount(scanStep<K, T>(rows, weight, splat(t[l]), r.first, range, prefixes));
        piece[l] = settle<K>(r.first, found, prefixes, windows[l]);
        longer |= uint32_t(found == kScanWidth && r.count > kScanWidth) << l;
    }
    for (; longer; longer &= longer - 1) {
        const int l = __builtin_ctz(longer);
        const PieceRange r = rows.ranges[cell[l]];
        __m512d weight[T];
        for (int a = 0; a < T; ++a) weight[a] = splat(w[a][l]);
        piece[l] = scanOn<K, T>(rows, weight, splat(t[l]), r.first + kScanWidth - 1,
                                r.first + r.count, windows[l]);
    }
    uint32_t redo = 0;
    for (int v = 0; v < count; ++v) {
        s[v].piece = _mm512_load_si512(piece + 8 * v);
        const __mmask8 found = _mm512_mask_cmpge_epi64_mask(
            s[v].live, s[v].piece, splat64(uint64_t(KernelPieces<K>::kFirst)));
        const __mmask8 missed = finish<K>(found, &windows[8 * v][0], s[v].t, &tau[v]);
        redo |= uint32_t(__mmask8(laneMask(n, v) & ~found) | missed) << (8 * v);
    }
    return redo;
}

template <KernelType K>
MCVR_V uint32_t sweepY(const ZMarginal& z, int64_t piece, const SweepRows<kTapCount<K>>& rows,
                       int64_t first, int n, double* zTau, int32_t* yPiece, double* yTau) {
    constexpr int T = kTapCount<K>;
    const DigitTableView table = radicalInverse3Table();
    __m512d window[kSolveWidth<K>];
    for (int i = 0; i < kSolveWidth<K>; ++i)
        window[i] = splat(z.prefix[piece - CdfWindow<K>::kBack + i]);
    const __m512i lane = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
    Inversions<T> s[kVectors];
    __m512d u[kVectors], zt[kVectors], tau[kVectors];
    const int count = vectorsFor(n);
    for (int v = 0; v < count; ++v) {
        const __m512i j = _mm512_add_epi64(lane, splat64(uint64_t(first + 8 * v)));
        s[v].live = laneMask(n, v);
        const __m512d target =
            massTargetX8(mul(_mm512_cvtepi64_pd(j), splat(z.uScale)), splat(z.total));
        zt[v] = solveTau<K>(window, target, s[v].live);
        tapWeights<K>(zt[v], s[v].w);
        u[v] = unit(radicalInverseX8(table, reverseBitsX8(j, z.m)));
    }
    const uint32_t redo = invert<K, T>(rows, s, u, n, tau);
    for (int v = 0; v < count; ++v) {
        const __mmask8 m = laneMask(n, v);
        _mm512_mask_storeu_pd(zTau + 8 * v, m, zt[v]);
        _mm512_mask_storeu_pd(yTau + 8 * v, m, tau[v]);
        _mm256_mask_storeu_epi32(yPiece + 8 * v, m, _mm512_cvtepi64_epi32(s[v].piece));
    }
    return redo;
}

// Samples j's positions u (x, y, z) into the store, in the lanes of `lanes`.
MCVR_V void storePositions(const PositionStore& store, __m512i j, const __m512d* u,
                           __mmask8 lanes) {
    alignas(64) int64_t at[8];
    _mm512_store_si512(at, _mm512_sub_epi64(j, splat64(1)));
    if (store.unorm16) {
        alignas(16) uint16_t q[3][8];
        for (int a = 0; a < 3; ++a)
            _mm_store_si128(reinterpret_cast<__m128i*>(q[a]),
                            quantize(u[a], store.lo[a], store.inverseExtent[a]));
        for (; lanes; lanes &= __mmask8(lanes - 1)) {
            const int l = __builtin_ctz(lanes);
            for (int a = 0; a < 3; ++a) store.unorm16[3 * at[l] + a] = q[a][l];
        }
    } else {
        alignas(32) float f[3][8];
        for (int a = 0; a < 3; ++a) _mm256_store_ps(f[a], _mm512_cvtpd_ps(u[a]));
        for (; lanes; lanes &= __mmask8(lanes - 1)) {
            const int l = __builtin_ctz(lanes);
            for (int a = 0; a < 3; ++a) store.float32[3 * at[l] + a] = f[a][l];
        }
    }
}

// The offsets across the z and y pieces of n <= 8 samples, zero past n.
MCVR_V inline void loadOffsets(const PieceOffsets* tau, int n, __m512d* z, __m512d* y) {
    const double* p = &tau->z;
    const __m512d lo = _mm512_maskz_loadu_pd(__mmask8((1u << std::min(2 * n, 8)) - 1), p);
    const __m512d hi = _mm512_maskz_loadu_pd(__mmask8((1u << std::max(2 * n - 8, 0)) - 1), p + 8);
    *z = _mm512_permutex2var_pd(lo, _mm512_set_epi64(14, 12, 10, 8, 6, 4, 2, 0), hi);
    *y = _mm512_permutex2var_pd(lo, _mm512_set_epi64(15, 13, 11, 9, 7, 5, 3, 1), hi);
}

template <KernelType K>
MCVR_V uint32_t sweepX(const SweepRows<kTapCount<K> * kTapCount<K>>& rows, int m,
                       const XSweepSamples& in, int n, const PositionStore& store) {
    constexpr int taps = kTapCount<K>, T = taps * taps;
    const DigitTableView table = radicalInverse5Table();
    Inversions<T> s[kVectors];
    __m512d u[kVectors], tau[kVectors], zt[kVectors], yt[kVectors];
    __m512i j[kVectors];
    const int count = vectorsFor(n);
    for (int v = 0; v < count; ++v) {
        const __mmask8 live = laneMask(n, v);
        s[v].live = live;
        const __m512i offset =
            _mm512_cvtepu16_epi64(_mm_maskz_loadu_epi16(live, in.offset + 8 * v));
        loadOffsets(in.tau + 8 * v, std::clamp(n - 8 * v, 0, 8), &zt[v], &yt[v]);
        j[v] = _mm512_add_epi64(offset, splat64(uint64_t(in.jb)));
        __m512d wz[taps], wy[taps];
        tapWeights<K>(zt[v], wz);
        tapWeights<K>(yt[v], wy);
        for (int a = 0; a < taps; ++a)
            for (int b = 0; b < taps; ++b) s[v].w[a * taps + b] = mul(wz[a], wy[b]);
        u[v] = unit(radicalInverseX8(table, reverseBitsX8(j[v], m)));
    }
    const uint32_t redo = invert<K, T>(rows, s, u, n, tau);
    const __m512d y0 = splat(pieceStart<K>(in.yPiece)), z0 = splat(pieceStart<K>(in.zPiece));
    for (int v = 0; v < count; ++v) {
        const __m512d x0 = add(_mm512_cvtepi64_pd(s[v].piece), splat(KernelPieces<K>::kOrigin));
        const __m512d position[3] = {add(x0, tau[v]), add(y0, yt[v]), add(z0, zt[v])};
        storePositions(store, j[v], position, __mmask8(laneMask(n, v) & ~(redo >> (8 * v))));
    }
    return redo;
}

#undef MCVR_V

}  // namespace

bool hasConditionalX8() {
    return hasAvx512Dq();
}

template <KernelType K>
uint32_t sweepYX8(const ZMarginal& z, int64_t piece, const SweepRows<kTapCount<K>>& rows,
                  int64_t first, int n, double* zTau, int32_t* yPiece, double* yTau) {
    const uint32_t redo = sweepY<K>(z, piece, rows, first, n, zTau, yPiece, yTau);
    clearUpperVectorState();
    return redo;
}

template <KernelType K>
uint32_t sweepXX8(const SweepRows<kTapCount<K> * kTapCount<K>>& rows, int m,
                  const XSweepSamples& samples, int n, const PositionStore& store) {
    const uint32_t redo = sweepX<K>(rows, m, samples, n, store);
    clearUpperVectorState();
    return redo;
}

#define MCVR_INSTANTIATE(K)                                                                  \
    template uint32_t sweepYX8<K>(const ZMarginal&, int64_t, const SweepRows<kTapCount<K>>&, \
                                  int64_t, int, double*, int32_t*, double*);                 \
    template uint32_t sweepXX8<K>(const SweepRows<kTapCount<K> * kTapCount<K>>&, int,        \
                                  const XSweepSamples&, int, const PositionStore&);
MCVR_INSTANTIATE(KernelType::Box)
MCVR_INSTANTIATE(KernelType::Tent)
MCVR_INSTANTIATE(KernelType::BSpline)
#undef MCVR_INSTANTIATE

}  // namespace mcvr

MCVR_X8_WARNINGS_ON
