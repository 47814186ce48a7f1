// Kernels: unit integral, CDF consistent with the density, and offsets drawn
// with the density of the kernel (chi-square, pooled cells, Sidak).

#include <gtest/gtest.h>

#include "core/sampling/counter_rng.h"
#include "core/sampling/kernel.h"
#include "core/sampling/kernel_offset.h"
#include "core/util/error.h"
#include "tests/support/statistics.h"

namespace mcvr {
namespace {

const KernelType kKernels[] = {KernelType::Box, KernelType::Tent, KernelType::BSpline};

TEST(Kernel, UnitIntegralAndSymmetricCdf) {
    for (KernelType k : kKernels) {
        const double r = kernelRadius(k);
        const int n = 200000;
        double integral = 0.0;
        for (int i = 0; i < n; ++i) {
            const double t = -r - 0.5 + (i + 0.5) * (2 * r + 1) / n;
            integral += kernelPdf(k, t) * (2 * r + 1) / n;
        }
        EXPECT_NEAR(integral, 1.0, 1e-6) << kernelName(k);
        EXPECT_DOUBLE_EQ(kernelCdf(k, -r), 0.0) << kernelName(k);
        EXPECT_DOUBLE_EQ(kernelCdf(k, r), 1.0) << kernelName(k);
        EXPECT_DOUBLE_EQ(kernelCdf(k, 0.0), 0.5) << kernelName(k);
        for (double t = -r; t <= r; t += 0.0625)
            EXPECT_NEAR(kernelCdf(k, t) + kernelCdf(k, -t), 1.0, 1e-15) << kernelName(k);
    }
}

TEST(Kernel, CdfDerivativeIsPdf) {
    for (KernelType k : kKernels) {
        const double r = kernelRadius(k), h = 1e-6;
        for (double t = -r + 0.013; t < r; t += 0.097) {
            const double d = (kernelCdf(k, t + h) - kernelCdf(k, t - h)) / (2 * h);
            EXPECT_NEAR(d, kernelPdf(k, t), 1e-6) << kernelName(k) << " at " << t;
        }
    }
}

TEST(Kernel, ParseNames) {
    EXPECT_EQ(parseKernel("tent"), KernelType::Tent);
    EXPECT_EQ(parseKernel("box"), KernelType::Box);
    EXPECT_EQ(parseKernel("bspline"), KernelType::BSpline);
    EXPECT_THROW(parseKernel("gauss"), ArgumentError);
}

template <KernelType K>
void expectOffsetsFollowKernel(double alpha) {
    const CounterRng rng(7);
    const double r = kernelRadius(K);
    const int bins = 80, n = 400000;
    std::vector<double> observed[3];
    for (auto& o : observed) o.assign(bins, 0.0);
    for (int s = 0; s < n; ++s) {
        const glm::dvec3 t = drawKernelOffset<K>(rng, uint64_t(s));
        for (int a = 0; a < 3; ++a) {
            ASSERT_GE(t[a], -r);
            ASSERT_LE(t[a], r);
            const int b = std::min(bins - 1, int((t[a] + r) / (2 * r) * bins));
            observed[a][size_t(b)] += 1.0;
        }
    }
    std::vector<double> expected(bins);
    for (int b = 0; b < bins; ++b)
        expected[size_t(b)] = n * (kernelCdf(K, -r + 2 * r * (b + 1) / bins) -
                                   kernelCdf(K, -r + 2 * r * b / bins));
    for (int a = 0; a < 3; ++a) {
        const auto result = test::chiSquare(observed[a], expected);
        EXPECT_GT(result.pValue, alpha) << kernelName(K) << " axis " << a << ": "
                                        << result.describe();
    }
}

TEST(Kernel, OffsetsFollowTheKernel) {
    const double alpha = test::sidak(0.01, 9);
    expectOffsetsFollowKernel<KernelType::Box>(alpha);
    expectOffsetsFollowKernel<KernelType::Tent>(alpha);
    expectOffsetsFollowKernel<KernelType::BSpline>(alpha);
}

TEST(CounterRng, DeterministicAndSeedDependent) {
    const CounterRng a(1), b(1), c(2);
    EXPECT_EQ(a.bits(123, 0), b.bits(123, 0));
    EXPECT_NE(a.bits(123, 0), c.bits(123, 0));
    EXPECT_NE(a.bits(123, 0), a.bits(123, 1));
    EXPECT_NE(a.bits(123, 0), a.bits(124, 0));
}

TEST(CounterRng, UniformMeanAndVariance) {
    const CounterRng rng(99);
    const int n = 1000000;
    double sum = 0.0, sum2 = 0.0;
    for (int k = 0; k < n; ++k) {
        const double u = rng.uniform(uint64_t(k), 0);
        sum += u;
        sum2 += u * u;
    }
    const double mean = sum / n, var = sum2 / n - mean * mean;
    // Standard error of the mean is sqrt(1/12 / n) = 2.9e-4: 5 sigma.
    EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
    EXPECT_NEAR(var, 1.0 / 12, 1e-3);
}

}  // namespace
}  // namespace mcvr
