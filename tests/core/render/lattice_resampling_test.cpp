// The lattice's pixel means: exact for images that are cubic along each
// axis, whatever the step and image size, and not for a quartic (the test
// can tell); the lattice places its points on the pixel corners it names.

#include <gtest/gtest.h>

#include <cmath>

#include "core/render/lattice_resampling.h"
#include "core/util/error.h"

namespace mcvr {
namespace {

/// The mean over [u, u + 1] of 1 + a x + b x^2 + c x^3 + d x^4.
double polynomialMean(double u, double a, double b, double c, double d) {
    const auto antiderivative = [&](double x) {
        return x + a * x * x / 2 + b * x * x * x / 3 + c * std::pow(x, 4) / 4 +
               d * std::pow(x, 5) / 5;
    };
    return antiderivative(u + 1.0) - antiderivative(u);
}

/// The largest difference between the pixel means of p(x) q(y), sampled on
/// a lattice of `step`, and their exact values.
double worstError(ImageSize size, int step, double quartic) {
    const auto p = [&](double x) { return 1 + 0.3 * x - 0.02 * x * x + 1e-3 * x * x * x; };
    const auto q = [&](double y) {
        return 1 - 0.1 * y + 0.01 * y * y - 2e-4 * y * y * y + quartic * std::pow(y, 4);
    };
    PixelLattice lattice(size, step);
    fillLattice(lattice, [&](double x, double y) { return p(x) * q(y); });
    const std::vector<double> image = latticePixelMeans(lattice, size);
    double worst = 0.0;
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u) {
            const double exact = polynomialMean(u, 0.3, -0.02, 1e-3, 0.0) *
                                 polynomialMean(v, -0.1, 0.01, -2e-4, quartic);
            worst = std::max(worst, std::abs(image[size_t(v * size.width + u)] - exact));
        }
    return worst;
}

TEST(LatticeResampling, PixelMeansOfACubicAreExactForEveryStep) {
    for (int step : {1, 2, 3, 4, 5, 8}) EXPECT_LT(worstError({37, 23}, step, 0.0), 1e-9) << step;
}

TEST(LatticeResampling, AQuarticIsNotReproduced) {
    EXPECT_GT(worstError({37, 23}, 4, 1e-5), 1e-4);
}

TEST(LatticeResampling, PointsSitOnEveryStepthPixelCornerWithOneBeforeAndTwoAfter) {
    const PixelLattice lattice({10, 7}, 3);
    EXPECT_EQ(lattice.columns, 4 + 3);
    EXPECT_EQ(lattice.rows, 3 + 3);
    EXPECT_EQ(lattice.x(0), -3.0);
    EXPECT_EQ(lattice.x(lattice.columns - 1), 15.0);
    EXPECT_EQ(lattice.y(1), 0.0);
    EXPECT_THROW(PixelLattice({4, 4}, 0), ArgumentError);
}

}  // namespace
}  // namespace mcvr
