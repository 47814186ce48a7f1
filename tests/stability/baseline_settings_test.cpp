// The classical baselines where their settings fail: Fourier volume
// rendering with nearest-neighbour resampling of the spectrum (ghosts of the
// periodic copies) and ray casting with a step longer than the voxels
// (aliasing along the ray). Each is measured against the exact image beside
// the good setting; `mcvr-server eval` charts both settings as well.

#include <gtest/gtest.h>

#include "core/reference/fourier_projector.h"
#include "core/reference/numerical_image.h"
#include "core/reference/ray_caster.h"
#include "tests/stability/stability_support.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

double rmsGray(const BaselineImage& image, const std::vector<double>& exact, ImageSize size) {
    const std::vector<float> f(image.intensity.begin(), image.intensity.end());
    return rmsDifferenceGray(f, exact, size);
}

TEST(BaselineSettings, NearestResamplingGhostsInFourierVolumeRendering) {
    auto volume = test::makeVolume(24, 20, 16, [](int64_t i, int64_t j, int64_t k) {
        const double r2 = (i - 13.2) * (i - 13.2) + (j - 8.7) * (j - 8.7) + (k - 7.4) * (k - 7.4);
        return float(std::exp(-r2 / 12.5));
    });
    const Camera camera = test::axisCamera(volume->info(), {48, 40}, 30, 20);
    const std::vector<double> exact = numericalImage(*volume, KernelType::Tent, camera);
    FourierOptions poor, good;
    poor.filter = FourierFilter::Nearest;
    good.filter = FourierFilter::Cubic;
    const double poorRms =
        rmsGray(FourierProjector(*volume, KernelType::Tent, poor).project(camera), exact, {48, 40});
    const double goodRms =
        rmsGray(FourierProjector(*volume, KernelType::Tent, good).project(camera), exact, {48, 40});
    test::report(
        "fourier: azimuth 30, elevation 20, padding 2: nearest %.2f, cubic %.3f gray "
        "levels RMS, ratio %.0f",
        poorRms, goodRms, poorRms / goodRms);
    EXPECT_GT(poorRms, 10.0 * goodRms);
    EXPECT_GT(poorRms, 2.0);
}

TEST(BaselineSettings, ALongRayCastingStepAliases) {
    // Random voxels: every frequency up to the grid's is present.
    auto volume = test::makeLumpyVolume(24, 24, 24, 9);
    const ReconstructedDensity density(*volume, KernelType::Tent);
    const Camera camera = test::axisCamera(volume->info(), {48, 48}, 30, 20);
    const std::vector<double> exact = numericalImage(density, camera);
    // What one ray per pixel misses at any step, the floor for both.
    const std::vector<double> centre = numericalImage(density, camera, {1, false});
    const std::vector<float> centreF(centre.begin(), centre.end());
    const double floor = rmsDifferenceGray(centreF, exact, camera.size());
    const double fine = rmsGray(rayCastImage(density, camera, {0.25}), exact, camera.size());
    const double coarse = rmsGray(rayCastImage(density, camera, {4.0}), exact, camera.size());
    const double fineAlias = rmsGray(rayCastImage(density, camera, {0.25}), centre, camera.size());
    const double coarseAlias = rmsGray(rayCastImage(density, camera, {4.0}), centre, camera.size());
    test::report(
        "ray casting: against the exact image step 0.25 %.3f, step 4 %.3f gray levels "
        "RMS (single-ray floor %.3f); against the exact centre ray (aliasing alone) "
        "%.4f and %.3f, ratio %.0f",
        fine, coarse, floor, fineAlias, coarseAlias, coarseAlias / fineAlias);
    EXPECT_GT(coarse, 2.0 * fine);
    EXPECT_GT(coarseAlias, 20.0 * fineAlias);
}

}  // namespace
}  // namespace mcvr
