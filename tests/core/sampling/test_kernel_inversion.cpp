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
