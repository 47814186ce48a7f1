#pragma once
// Exact inversion of a 1-D reconstruction g(x) = sum_i c_i h(x - i), the
// building block of the quasi-Monte Carlo sampler (Sec. 6): the marginal of z
// and the conditionals of y and x are all such series, with coefficients
// that are kernel-weighted sums of slice and row sums.
//
// A series is given by its prefix sums P(i) = c_0 + ... + c_i, which are
// linear in the coefficients, so the prefix of a weighted mixture of rows is
// the same mixture of their prefixes. Between breakpoints (integers for tent
// and B-spline, half-integers for box) g is a polynomial of degree
// order - 1, so the CDF G is piecewise linear (box), quadratic (tent) or
// quartic (B-spline). G at a breakpoint is a short combination of prefixes:
//   box      G(m - 1/2) = P(m - 1)
//   tent     G(m)       = (P(m - 1) + P(m)) / 2
//   B-spline G(m)       = (P(m - 2) + 11 P(m - 1) + 11 P(m) + P(m + 1)) / 24
// The inverse finds the piece by bisection on these values and solves the
// polynomial inside it: in closed form for box and tent, by safeguarded
// Newton iteration for the B-spline's quartic.

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>

#include "core/sampling/kernel.h"

namespace mcvr {

/// Prefix sums padded so that P(i) may be read for i in [-kPad, n + kPad):
/// zeros before the series, the total after it.
inline constexpr int64_t kPrefixPad = 4;

/// Where an inverted coordinate fell: piece m and the fraction tau in [0, 1]
/// across it. The coordinate is breakpoint(m) + tau.
struct PiecePosition {
    int64_t piece = 0;
    double tau = 0.0;
};

template <KernelType K>
struct KernelPieces;

template <>
struct KernelPieces<KernelType::Box> {
    static constexpr int64_t kFirst = 0;  // pieces m = 0 .. n-1 over [m - 1/2, m + 1/2]
    static constexpr int64_t kLastOffset = 0;
    static constexpr double kOrigin = -0.5;
};
template <>
struct KernelPieces<KernelType::Tent> {
    static constexpr int64_t kFirst = -1;  // pieces m = -1 .. n-1 over [m, m + 1]
    static constexpr int64_t kLastOffset = 0;
    static constexpr double kOrigin = 0.0;
};
template <>
struct KernelPieces<KernelType::BSpline> {
    static constexpr int64_t kFirst = -2;  // pieces m = -2 .. n over [m, m + 1]
    static constexpr int64_t kLastOffset = 1;
    static constexpr double kOrigin = 0.0;
};

/// The prefixes that the CDF at the left end of piece m combines (see
/// above): P(m - kBack + i) for i in [0, kWidth).
template <KernelType K>
struct CdfWindow {
    static constexpr int64_t kBack = K == KernelType::BSpline ? 2 : 1;
    static constexpr int kWidth = K == KernelType::Box ? 1 : (K == KernelType::Tent ? 2 : 4);
};

/// The CDF at the left end of a piece from its window of prefixes v.
template <KernelType K>
inline double cdfFromWindow(const double* v) {
    if constexpr (K == KernelType::Box) {
        return v[0];
    } else if constexpr (K == KernelType::Tent) {
        return 0.5 * (v[0] + v[1]);
    } else {
        return (v[0] + 11.0 * (v[1] + v[2]) + v[3]) * (1.0 / 24.0);
    }
}

/// CDF of the series at the left end of piece m.
template <KernelType K, class Series>
inline double cdfAtPiece(const Series& s, int64_t m) {
    double v[CdfWindow<K>::kWidth];
    for (int i = 0; i < CdfWindow<K>::kWidth; ++i) v[i] = s.P(m - CdfWindow<K>::kBack + i);
    return cdfFromWindow<K>(v);
}

/// Coordinate of the left end of piece m.
template <KernelType K>
inline double pieceStart(int64_t m) {
    return double(m) + KernelPieces<K>::kOrigin;
}

namespace detail {

// Integral of the uniform cubic B-spline segment over [0, tau], given the
// four coefficients whose basis functions overlap the piece.
inline double bsplinePieceIntegral(const double c[4], double t) {
    const double t2 = t * t, t3 = t2 * t, t4 = t3 * t;
    const double s = 1.0 - t;
    const double i0 = (1.0 - s * s * s * s) / 24.0;
    const double i1 = (0.75 * t4 - 2.0 * t3 + 4.0 * t) / 6.0;
    const double i2 = (-0.75 * t4 + t3 + 1.5 * t2 + t) / 6.0;
    const double i3 = t4 / 24.0;
    return c[0] * i0 + c[1] * i1 + c[2] * i2 + c[3] * i3;
}

inline double bsplinePieceDensity(const double c[4], double t) {
    const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
    return (c[0] * s * s * s + c[1] * (3.0 * t3 - 6.0 * t2 + 4.0) +
            c[2] * (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) + c[3] * t3) /
           6.0;
}

// Solves the quartic CDF of a B-spline piece for tau in [0, 1]: Newton steps
// kept inside a shrinking bracket, which the monotone CDF guarantees.
inline double solveBSplinePiece(const double c[4], double delta) {
    double lo = 0.0, hi = 1.0;
    const double mass = bsplinePieceIntegral(c, 1.0);
    double t = std::clamp(delta / mass, 0.0, 1.0);
    for (int it = 0; it < 60; ++it) {
        const double f = bsplinePieceIntegral(c, t) - delta;
        if (f > 0.0)
            hi = t;
        else
            lo = t;
        const double d = bsplinePieceDensity(c, t);
        double next = d > 0.0 ? t - f / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - t) < 1e-14) return next;
        t = next;
    }
    return t;
}

}  // namespace detail

/// The mass t = u * total at which a CDF is inverted, kept below the total
/// so that it falls inside a piece with mass.
inline double massTarget(double u, double total) {
    const double t = u * total;
    return t < total ? t : std::nextafter(total, 0.0);
}

/// The piece m in [lo, hi) with G(m) <= t < G(m + 1), given G(lo) <= t < G(hi).
/// G is non-decreasing in floating point too (prefix sums of non-negative
/// terms, mixed with non-negative weights, each operation rounding
/// monotonically), so exactly one piece qualifies and every search that
/// brackets t finds the same one. This one bisects without branches (the
/// step is masked by the comparison, which compilers keep as arithmetic
/// where they turn a conditional expression into a jump): the comparisons
/// of a CDF search are unpredictable, and a mispredicted jump costs more
/// than the arithmetic.
template <KernelType K, class Series>
inline int64_t findPiece(const Series& s, int64_t lo, int64_t hi, double t) {
    int64_t len = hi - lo;  // the piece lies in [lo, lo + len)
    while (len > 1) {
        const int64_t half = len / 2;
        lo += half & -int64_t(cdfAtPiece<K>(s, lo + half) <= t);
        len -= half;
    }
    return lo;
}

/// findPiece for n series that mix the same T padded prefix arrays `rows`,
/// series i with the weights w[i * T ..], its own target t[i] and its own
/// range [piece[i], piece[i] + len[i]); on return piece[i] is the piece
/// found. The searches run in lockstep, as many steps as the widest range
/// needs (a narrower one stops moving once its length is 1): one search is
/// a chain of dependent loads and compares that leaves the processor idle,
/// and n of them side by side overlap. The sums are those of
/// WeightedPrefixes, term by term in the same order.
template <KernelType K, int T>
inline void findMixedPieces(const double* const* rows, const double* w, const double* t, int n,
                            int64_t* piece, int64_t* len) {
    using Window = CdfWindow<K>;
    const double* r[T];
    for (int a = 0; a < T; ++a) r[a] = rows[a] - Window::kBack;
    int64_t widest = 1;
    for (int i = 0; i < n; ++i) widest = std::max(widest, len[i]);
    for (; widest > 1; widest -= widest / 2) {
        for (int i = 0; i < n; ++i) {
            const int64_t half = len[i] / 2;
            const int64_t m = piece[i] + half;
            double v[Window::kWidth] = {};
            for (int a = 0; a < T; ++a)
                for (int e = 0; e < Window::kWidth; ++e) v[e] += w[i * T + a] * r[a][m + e];
            piece[i] += half & -int64_t(cdfFromWindow<K>(v) <= t[i]);
            len[i] -= half;
        }
    }
}

/// The prefixes around piece m that solvePiece reads, which also give G(m)
/// (the first kWidth) and G(m + 1) (the last kWidth): P(m - kBack + i) for
/// i in [0, kSolveWidth).
template <KernelType K>
inline constexpr int kSolveWidth = CdfWindow<K>::kWidth + 1;

/// Whether piece m, with v its solve window, holds t: G(m) <= t < G(m + 1),
/// which only the piece that findPiece returns satisfies.
template <KernelType K>
inline bool windowHolds(const double* v, double t) {
    return cdfFromWindow<K>(v) <= t && t < cdfFromWindow<K>(v + 1);
}

/// Where inside piece m, with v its solve window, the CDF reaches t.
template <KernelType K>
inline PiecePosition solveInWindow(const double* v, int64_t m, double t) {
    const double delta = t - cdfFromWindow<K>(v);
    PiecePosition pos{m, 0.0};
    if (delta <= 0.0) return pos;
    if constexpr (K == KernelType::Box) {
        pos.tau = delta / (v[1] - v[0]);
    } else if constexpr (K == KernelType::Tent) {
        // Mass over [m, m + tau] is a tau + (b - a) tau^2 / 2; the root is
        // written so that it neither cancels nor divides by b - a.
        const double a = v[1] - v[0];
        const double b = v[2] - v[1];
        const double disc = std::max(0.0, a * a + 2.0 * (b - a) * delta);
        pos.tau = 2.0 * delta / (a + std::sqrt(disc));
    } else {
        const double c[4] = {v[1] - v[0], v[2] - v[1], v[3] - v[2], v[4] - v[3]};
        pos.tau = detail::solveBSplinePiece(c, delta);
    }
    pos.tau = std::clamp(pos.tau, 0.0, 1.0);
    return pos;
}

/// Fills v with the solve window of piece m of series s.
template <KernelType K, class Series>
inline void solveWindow(const Series& s, int64_t m, double* v) {
    for (int i = 0; i < kSolveWidth<K>; ++i) v[i] = s.P(m - CdfWindow<K>::kBack + i);
}

/// Where inside piece m, which holds the mass t (G(m) <= t), the CDF of `s`
/// reaches t.
template <KernelType K, class Series>
inline PiecePosition solvePiece(const Series& s, int64_t m, double t) {
    double v[kSolveWidth<K>];
    solveWindow<K>(s, m, v);
    return solveInWindow<K>(v, m, t);
}

/// Quantile guide of a series: for the N + 1 fractions u_c = c / N of its
/// mass, q[c] is the piece that holds u_c G(end) (the largest m with G(m) <=
/// u_c G(end)). q grows with u, so a fraction in [u_c, u_c+1) falls in
/// pieces [q[c], q[c + 1]]; and the piece of a mixture of series with
/// non-negative weights lies between the least and the greatest piece of
/// its parts that have mass, since its CDF lies between theirs. These
/// bounds hold in exact arithmetic only: searches use them to start, and
/// check what they find. Returns false, leaving q alone, for a series
/// without mass.
template <KernelType K, class Series>
inline bool quantileGuide(const Series& s, int64_t n, int N, int32_t* q) {
    using Pieces = KernelPieces<K>;
    const int64_t end = n + Pieces::kLastOffset;
    const double total = cdfAtPiece<K>(s, end);
    if (!(total > 0.0)) return false;
    int64_t m = Pieces::kFirst;
    for (int c = 0; c <= N; ++c) {
        const double t = total * (double(c) / N);
        while (m + 1 < end && cdfAtPiece<K>(s, m + 1) <= t) ++m;
        q[c] = int32_t(m);
    }
    return true;
}

/// Inverts the CDF of series `s` (n coefficients) at the fraction u in [0, 1)
/// of its total mass. Never returns a piece without mass.
template <KernelType K, class Series>
inline PiecePosition invertSeries(const Series& s, int64_t n, double u) {
    using Pieces = KernelPieces<K>;
    const int64_t end = n + Pieces::kLastOffset;  // G(end) is the total
    const double total = cdfAtPiece<K>(s, end);
    assert(total > 0.0);
    const double t = massTarget(u, total);
    return solvePiece<K>(s, findPiece<K>(s, Pieces::kFirst, end, t), t);
}

/// Kernel weights h(x - i) of the indices i = first .. first + count - 1 for
/// a point at tau across piece m; the other indices have weight 0.
struct KernelTaps {
    int64_t first = 0;
    int count = 0;
    double w[4] = {0, 0, 0, 0};
};

/// KernelTaps::count of kernel K.
template <KernelType K>
inline constexpr int kTapCount = K == KernelType::Box ? 1 : (K == KernelType::Tent ? 2 : 4);

template <KernelType K>
inline KernelTaps kernelTaps(const PiecePosition& p) {
    KernelTaps taps;
    const double t = p.tau;
    if constexpr (K == KernelType::Box) {
        taps.first = p.piece;
        taps.count = 1;
        taps.w[0] = 1.0;
    } else if constexpr (K == KernelType::Tent) {
        taps.first = p.piece;
        taps.count = 2;
        taps.w[0] = 1.0 - t;
        taps.w[1] = t;
    } else {
        const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
        taps.first = p.piece - 1;
        taps.count = 4;
        taps.w[0] = s * s * s / 6.0;
        taps.w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
        taps.w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
        taps.w[3] = t3 / 6.0;
    }
    return taps;
}

/// A series stored as one padded prefix array (offset so that p[0] = P(0)).
struct PrefixSeries {
    const double* p = nullptr;
    double P(int64_t i) const { return p[i]; }
};

/// A weighted mixture of T padded prefix arrays: the prefix of the mixture
/// of their series, summed in the order of the arrays.
template <int T>
struct WeightedPrefixes {
    const double* const* p = nullptr;  // T arrays, offset as in PrefixSeries
    const double* w = nullptr;         // T weights
    double P(int64_t i) const {
        double s = 0.0;
        for (int t = 0; t < T; ++t) s += w[t] * p[t][i];
        return s;
    }
};

}  // namespace mcvr
