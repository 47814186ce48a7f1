// The closed-form kernel taps used to interpolate grid gradients agree with
// kernelPdf, tap by tap, and leave out grid points outside the volume.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/shading/kernel_taps.h"

namespace mcvr {
namespace {

TEST(KernelTaps, WeightsAreTheKernelAtEveryTap) {
    std::mt19937_64 rng(7);
    const int64_t n = 9;
    for (KernelType k : {KernelType::Box, KernelType::Tent, KernelType::BSpline}) {
        const double r = kernelRadius(k);
        std::uniform_real_distribution<double> position(-r, double(n - 1) + r);
        for (int trial = 0; trial < 20000; ++trial) {
            const double u = position(rng);
            const AxisTaps taps = axisTaps(k, u, n);
            // Every grid point within the support has its tap, with h(u - i).
            for (int64_t i = 0; i < n; ++i) {
                const double expected = kernelPdf(k, u - double(i));
                const bool tapped = i >= taps.first && i < taps.first + taps.count;
                const double got = tapped ? taps.w[i - taps.first] : 0.0;
                ASSERT_NEAR(got, expected, 1e-12) << kernelName(k) << " u " << u << " i " << i;
            }
        }
    }
}

TEST(KernelTaps, InteriorWeightsSumToOneAndEdgesDropOutsideTaps) {
    for (KernelType k : {KernelType::Box, KernelType::Tent, KernelType::BSpline}) {
        const AxisTaps inside = axisTaps(k, 4.3, 9);
        double sum = 0.0;
        for (int t = 0; t < inside.count; ++t) sum += inside.w[t];
        EXPECT_NEAR(sum, 1.0, 1e-12) << kernelName(k);
        EXPECT_EQ(inside.count, kernelOrder(k));
        const AxisTaps edge = axisTaps(k, -0.2, 9);
        EXPECT_EQ(edge.first, 0);
        EXPECT_LT(edge.count, kernelOrder(k) + (k == KernelType::Box ? 1 : 0));
    }
    const AxisTaps outside = axisTaps(KernelType::Tent, 9.5, 9);
    EXPECT_EQ(outside.count, 0);
}

}  // namespace
}  // namespace mcvr
