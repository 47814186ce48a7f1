// A perspective camera close to the volume and inside it. The Monte Carlo
// image stays an unbiased estimate of each pixel's pyramid (samples behind
// the eye are counted in M but land in no pixel); the single-ray caster
// misses the pixel integral most where the pyramids widen fastest.

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "core/reference/numerical_image.h"
#include "core/reference/ray_caster.h"
#include "core/render/view_budget.h"
#include "tests/stability/stability_support.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

std::unique_ptr<InMemoryVolume> blob() {
    return test::makeVolume(20, 20, 20, [](int64_t i, int64_t j, int64_t k) {
        const double r2 = (i - 9.0) * (i - 9.0) + (j - 10.5) * (j - 10.5) + (k - 9.5) * (k - 9.5);
        return float(std::exp(-r2 / 30.0) + 0.02);
    });
}

Camera perspectiveCamera(const VolumeInfo& info, double distance, double fov) {
    ViewParams view;
    view.perspective = true;
    view.fovDeg = fov;
    view.distance = distance;
    view.azimuthDeg = 20;
    view.elevationDeg = 10;
    return Camera(info, view, {32, 32});
}

TEST(Perspective, CloseAndInsideTheVolumeMonteCarloMatchesTheReference) {
    auto volume = blob();
    const ReconstructedDensity density(*volume, KernelType::Tent);
    const uint64_t m = 1 << 20;
    const PointCloud cloud = test::sampleCloud(*volume, m, 21);
    // R0 = 17.3 voxels; the box's faces are 10 from the origin: distance 1.2
    // puts the eye 10.8 from the origin (just outside), 0.3 puts it inside.
    struct Case {
        double distance, fov;
        const char* name;
    };
    for (const Case& c : {Case{1.2, 60, "close"}, Case{0.3, 90, "inside"}}) {
        SCOPED_TRACE(c.name);
        const Camera camera = perspectiveCamera(volume->info(), c.distance, c.fov);
        const std::vector<double> exact = numericalImage(density, camera);
        const Accumulator acc = test::renderCloud(cloud, camera);
        const test::Comparison mc = test::compareWithReference(acc, exact);
        const BaselineImage ray = rayCastImage(density, camera, {0.5});
        const std::vector<float> rayImage(ray.intensity.begin(), ray.intensity.end());
        const double rayRms = rmsDifferenceGray(rayImage, exact, camera.size());
        const ViewBudget b = viewBudget(acc, volume->info(), camera);
        test::report(
            "perspective %s (distance %.1f R, fov %.0f): %.1f %% of the samples in "
            "the image; MC RMS %.3f against Eq. 13's %.3f gray levels, mean z^2 %.3f "
            "over %zu pixels, mean z %.3f; ray caster (step 0.5) RMS %.3f",
            c.name, c.distance, c.fov, 100 * b.fractionInImage, mc.rmsGray, mc.predictedGray,
            mc.meanSquareZ, mc.occupied, mc.meanZ, rayRms);
        ASSERT_GT(mc.occupied, 300u);
        EXPECT_NEAR(mc.rmsGray / mc.predictedGray, 1.0, 4 * mc.rmsRatioSd);
        EXPECT_NEAR(mc.meanSquareZ, 1.0, 4 * mc.meanSquareZSd);
        EXPECT_LT(std::abs(mc.meanZ), 4.0 / std::sqrt(double(mc.occupied)));
        EXPECT_GE(mc.within4, 1.0 - 2.0 / 1024);
        // The estimate the image carries agrees with the prediction.
        EXPECT_NEAR(mc.estimatedGray / mc.predictedGray, 1.0, 0.05);
        // The share in the image is the reference's (binomial, 5 sd).
        const double share = std::accumulate(exact.begin(), exact.end(), 0.0);
        EXPECT_NEAR(b.fractionInImage, share, 5 * std::sqrt(share * (1 - share) / double(m)));
        // The ray caster has no noise but misses the pyramid: measured 0.06
        // and 0.01 gray levels (printed above); the bound is five times the
        // larger, a regression bound rather than a theory.
        EXPECT_LT(rayRms, 0.3);
    }
}

}  // namespace
}  // namespace mcvr
