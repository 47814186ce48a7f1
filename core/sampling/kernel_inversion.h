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

/// CDF of the series at the left end of piece m.
template <KernelType K, class Series>
inline double cdfAtPiece(const Series& s, int64_t m) {
    if constexpr (K == KernelType::Box) {
        return s.P(m - 1);
    } else if constexpr (K == KernelType::Tent) {
        return 0.5 * (s.P(m - 1) + s.P(m));
    } else {
        return (s.P(m - 2) + 11.0 * (s.P(m - 1) + s.P(m)) + s.P(m + 1)) * (1.0 / 24.0);
    }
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
        if (f > 0.0) hi = t; else lo = t;
        const double d = bsplinePieceDensity(c, t);
        double next = d > 0.0 ? t - f / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - t) < 1e-14) return next;
        t = next;
    }
    return t;
}

}  // namespace detail

/// Inverts the CDF of series `s` (n coefficients) at the fraction u in [0, 1)
/// of its total mass. Never returns a piece without mass.
template <KernelType K, class Series>
inline PiecePosition invertSeries(const Series& s, int64_t n, double u) {
    using Pieces = KernelPieces<K>;
    int64_t lo = Pieces::kFirst;                  // G(lo) <= t
    int64_t hi = n + Pieces::kLastOffset;         // G(hi) > t: the end of the last piece
    const double total = cdfAtPiece<K>(s, hi);
    assert(total > 0.0);
    double t = u * total;
    if (!(t < total)) t = std::nextafter(total, 0.0);
    while (hi - lo > 1) {
        const int64_t mid = lo + (hi - lo) / 2;
        if (cdfAtPiece<K>(s, mid) <= t) lo = mid; else hi = mid;
    }
    const double delta = t - cdfAtPiece<K>(s, lo);
    PiecePosition pos{lo, 0.0};
    if (delta <= 0.0) return pos;
    if constexpr (K == KernelType::Box) {
        pos.tau = delta / (s.P(lo) - s.P(lo - 1));
    } else if constexpr (K == KernelType::Tent) {
        // Mass over [m, m + tau] is a tau + (b - a) tau^2 / 2; the root is
        // written so that it neither cancels nor divides by b - a.
        const double a = s.P(lo) - s.P(lo - 1);
        const double b = s.P(lo + 1) - s.P(lo);
        const double disc = std::max(0.0, a * a + 2.0 * (b - a) * delta);
        pos.tau = 2.0 * delta / (a + std::sqrt(disc));
    } else {
        const double c[4] = {s.P(lo - 1) - s.P(lo - 2), s.P(lo) - s.P(lo - 1),
                             s.P(lo + 1) - s.P(lo), s.P(lo + 2) - s.P(lo + 1)};
        pos.tau = detail::solveBSplinePiece(c, delta);
    }
    pos.tau = std::clamp(pos.tau, 0.0, 1.0);
    return pos;
}

/// Kernel weights h(x - i) of the indices i = first .. first + count - 1 for
/// a point at tau across piece m; the other indices have weight 0.
struct KernelTaps {
    int64_t first = 0;
    int count = 0;
    double w[4] = {0, 0, 0, 0};
};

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

}  // namespace mcvr
