// The exact 1-D inversion behind the QMC sampler: G(x(u)) = u * total to
// rounding, for every kernel, on series with empty stretches.

#include <gtest/gtest.h>

#include <random>

#include "core/sampling/kernel_inversion.h"

namespace mcvr {
namespace {

struct PaddedSeries {
    std::vector<double> c, prefix;
    explicit PaddedSeries(std::vector<double> coefficients) : c(std::move(coefficients)) {
        const int64_t n = int64_t(c.size());
        prefix.assign(size_t(n + 2 * kPrefixPad), 0.0);
        double run = 0.0;
        for (int64_t i = 0; i < n + kPrefixPad; ++i) {
            if (i < n) run += c[size_t(i)];
            prefix[size_t(kPrefixPad + i)] = run;
        }
    }
    PrefixSeries series() const { return {prefix.data() + kPrefixPad}; }
    double cdf(KernelType k, double x) const {
        double s = 0.0;
        for (size_t i = 0; i < c.size(); ++i) s += c[i] * kernelCdf(k, x - double(i));
        return s;
    }
    double pdf(KernelType k, double x) const {
        double s = 0.0;
        for (size_t i = 0; i < c.size(); ++i) s += c[i] * kernelPdf(k, x - double(i));
        return s;
    }
    double total() const { return prefix.back(); }
};

template <KernelType K>
void expectExactInverse(const PaddedSeries& s) {
    const int64_t n = int64_t(s.c.size());
    for (int q = 0; q < 2000; ++q) {
        const double u = (q + 0.37) / 2000.0;
        const PiecePosition p = invertSeries<K>(s.series(), n, u);
        const double x = pieceStart<K>(p.piece) + p.tau;
        ASSERT_GE(p.tau, 0.0);
        ASSERT_LE(p.tau, 1.0);
        EXPECT_NEAR(s.cdf(K, x), u * s.total(), 1e-11 * s.total())
            << kernelName(K) << " u=" << u << " x=" << x;
        // A sample never lands where the density is zero (up to the edges
        // of a support, where it vanishes continuously).
        EXPECT_GT(s.pdf(K, x) + s.pdf(K, x + 1e-6) + s.pdf(K, x - 1e-6), 0.0) << kernelName(K);
    }
}

TEST(KernelInversion, ExactForRandomSeriesWithGaps) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> value(0.0, 10.0);
    for (int trial = 0; trial < 5; ++trial) {
        std::vector<double> c(9);
        for (auto& x : c) x = value(rng);
        c[2] = c[3] = 0.0;  // a gap inside
        c[0] = 0.0;         // an empty first coefficient
        const PaddedSeries s(c);
        expectExactInverse<KernelType::Box>(s);
        expectExactInverse<KernelType::Tent>(s);
        expectExactInverse<KernelType::BSpline>(s);
    }
}

TEST(KernelInversion, SingleCoefficient) {
    const PaddedSeries s({4.0});
    expectExactInverse<KernelType::Box>(s);
    expectExactInverse<KernelType::Tent>(s);
    expectExactInverse<KernelType::BSpline>(s);
    // Tent: the median of a lone tent is its centre.
    const PiecePosition p = invertSeries<KernelType::Tent>(s.series(), 1, 0.5);
    EXPECT_NEAR(pieceStart<KernelType::Tent>(p.piece) + p.tau, 0.0, 1e-12);
}

TEST(KernelInversion, TapsSumToOneAndMatchTheKernel) {
    for (double x : {-0.7, 0.0, 0.3, 2.5, 3.999}) {
        const PiecePosition tent{int64_t(std::floor(x)), x - std::floor(x)};
        const KernelTaps t = kernelTaps<KernelType::Tent>(tent);
        double sum = 0.0;
        for (int a = 0; a < t.count; ++a) {
            EXPECT_NEAR(t.w[a], kernelPdf(KernelType::Tent, x - double(t.first + a)), 1e-15);
            sum += t.w[a];
        }
        EXPECT_NEAR(sum, 1.0, 1e-15);
        const KernelTaps b = kernelTaps<KernelType::BSpline>(tent);
        sum = 0.0;
        for (int a = 0; a < b.count; ++a) {
            EXPECT_NEAR(b.w[a], kernelPdf(KernelType::BSpline, x - double(b.first + a)), 1e-15);
            sum += b.w[a];
        }
        EXPECT_NEAR(sum, 1.0, 1e-15);
    }
}

}  // namespace
}  // namespace mcvr

namespace mcvr {
namespace {

// Series with long empty stretches and repeated values, where the CDF is
// flat and a target can equal a breakpoint's value exactly.
std::vector<PaddedSeries> flatSeries() {
    std::vector<PaddedSeries> out;
    out.emplace_back(std::vector<double>{0, 0, 3, 0, 0, 0, 1, 1, 0, 5, 0, 0});
    out.emplace_back(std::vector<double>{7});
    out.emplace_back(std::vector<double>{0, 0, 0, 2});
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> value(0, 3);
    std::vector<double> c(40);
    for (auto& x : c) x = value(rng) == 0 ? 0.0 : double(value(rng));
    out.emplace_back(c);
    return out;
}

// The definition findPiece stands for: the largest m with G(m) <= t.
template <KernelType K>
int64_t lastPieceAtMost(const PrefixSeries& s, int64_t n, double t) {
    int64_t m = KernelPieces<K>::kFirst;
    while (m + 1 < n + KernelPieces<K>::kLastOffset && cdfAtPiece<K>(s, m + 1) <= t) ++m;
    return m;
}

// Targets at every breakpoint value, just around it, and in between.
template <KernelType K>
std::vector<double> targets(const PrefixSeries& s, int64_t n) {
    const int64_t end = n + KernelPieces<K>::kLastOffset;
    const double total = cdfAtPiece<K>(s, end);
    std::vector<double> t;
    for (int64_t m = KernelPieces<K>::kFirst; m < end; ++m) {
        const double g = cdfAtPiece<K>(s, m);
        for (double x : {g, std::nextafter(g, 0.0), std::nextafter(g, total),
                         0.5 * (g + cdfAtPiece<K>(s, m + 1))})
            if (x >= 0.0 && x < total) t.push_back(x);
    }
    return t;
}

template <KernelType K>
void expectSearchesAgree() {
    using Pieces = KernelPieces<K>;
    for (const PaddedSeries& p : flatSeries()) {
        const int64_t n = int64_t(p.c.size()), end = n + Pieces::kLastOffset;
        const PrefixSeries s = p.series();
        for (double t : targets<K>(s, n)) {
            const int64_t want = lastPieceAtMost<K>(s, n, t);
            ASSERT_EQ(findPiece<K>(s, Pieces::kFirst, end, t), want) << kernelName(K) << " t=" << t;
            double v[kSolveWidth<K>];
            solveWindow<K>(s, want, v);
            EXPECT_TRUE(windowHolds<K>(v, t));
            if (want > Pieces::kFirst) {
                solveWindow<K>(s, want - 1, v);
                EXPECT_FALSE(windowHolds<K>(v, t)) << "a second piece claims t=" << t;
            }
            // The lockstep search on one series, from any range that holds the answer.
            const double* rows[1] = {p.prefix.data() + kPrefixPad};
            const double w[3] = {1.0, 1.0, 1.0};
            const double tt[3] = {t, t, t};
            int64_t piece[3] = {Pieces::kFirst, want, std::max(Pieces::kFirst, want - 3)};
            int64_t len[3] = {end - Pieces::kFirst, 1, std::min(end, want + 5) - piece[2]};
            findMixedPieces<K, 1>(rows, w, tt, 3, piece, len);
            for (int i = 0; i < 3; ++i) EXPECT_EQ(piece[i], want) << kernelName(K) << " lane " << i;
        }
    }
}

TEST(KernelInversion, SearchesFindTheLastPieceAtOrBelowTheTarget) {
    expectSearchesAgree<KernelType::Box>();
    expectSearchesAgree<KernelType::Tent>();
    expectSearchesAgree<KernelType::BSpline>();
}

// A mixture's piece lies between its parts' pieces for the same fraction of
// their own mass, which is what lets a search start from the guides.
template <KernelType K>
void expectGuidesBracketMixtures() {
    using Pieces = KernelPieces<K>;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> value(0.0, 1.0);
    constexpr int kCells = 16;
    int inside = 0, total = 0;
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<PaddedSeries> parts;
        for (int r = 0; r < 2; ++r) {
            std::vector<double> c(30);
            for (auto& x : c) x = value(rng) < 0.3 ? 0.0 : value(rng);
            parts.emplace_back(c);
        }
        int32_t guide[2][kCells + 1];
        for (int r = 0; r < 2; ++r)
            ASSERT_TRUE(quantileGuide<K>(parts[size_t(r)].series(), 30, kCells, guide[r]));
        const double* rows[2] = {parts[0].prefix.data() + kPrefixPad,
                                 parts[1].prefix.data() + kPrefixPad};
        const double w[2] = {value(rng), value(rng)};
        const WeightedPrefixes<2> mix{rows, w};
        const int64_t end = 30 + Pieces::kLastOffset;
        for (int q = 0; q < 200; ++q) {
            const double u = (q + 0.5) / 200.0;
            const double t = massTarget(u, cdfAtPiece<K>(mix, end));
            const int64_t m = findPiece<K>(mix, Pieces::kFirst, end, t);
            const int c = std::min(int(u * kCells), kCells - 1);
            const int64_t lo = std::min(guide[0][c], guide[1][c]),
                          hi = std::max(guide[0][c + 1], guide[1][c + 1]);
            inside += lo <= m && m <= hi;
            ++total;
        }
    }
    // Exact in exact arithmetic; rounding may move a target on a flat
    // stretch across its end, which the samplers check for.
    EXPECT_GE(inside, total - total / 100) << kernelName(K);
}

TEST(KernelInversion, QuantileGuidesBracketMixtures) {
    expectGuidesBracketMixtures<KernelType::Box>();
    expectGuidesBracketMixtures<KernelType::Tent>();
    expectGuidesBracketMixtures<KernelType::BSpline>();
}

}  // namespace
}  // namespace mcvr
