// Volumes where methods fail in other ways: all the mass in one voxel, one
// voxel holding almost all of it, voxels five times deeper than wide, and a
// volume one slice thin. Each image is held to the exact axis reference.
// (The empty volume goes through the commands: stability_commands_test.cpp.)

#include <cmath>

#include <gtest/gtest.h>

#include "core/reference/axis_projection.h"
#include "core/sampling/kernel.h"
#include "tests/stability/stability_support.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

// One voxel holds all the mass: the image is the kernel's footprint, the
// tent's CDF differenced over each pixel's edges along both image axes.
TEST(SingleBrightVoxel, ImageIsTheKernelFootprint) {
    auto volume = test::makeVolume(9, 9, 9, [](int64_t i, int64_t j, int64_t k) {
        return i == 4 && j == 3 && k == 5 ? 200.f : 0.f;
    });
    const ImageSize size{24, 24};
    const double zoom = 3.0;  // pixels of 0.22 voxel: the footprint spans ~9 x 9 of them
    const Camera camera = test::axisCamera(volume->info(), size, 0, 0, zoom);
    const std::vector<double> exact = exactAxisImage(*volume, KernelType::Tent, camera);
    // The voxel sits at world (4.5 - 4.5, 3.5 - 4.5) = (0, -1) in x, y.
    const double p = camera.pixelSize();
    double worst = 0;
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u) {
            const double x0 = (u - 0.5 * size.width) * p, y1 = (0.5 * size.height - v) * p;
            const double fx = kernelCdf(KernelType::Tent, x0 + p) - kernelCdf(KernelType::Tent, x0);
            const double fy =
                kernelCdf(KernelType::Tent, y1 + 1.0) - kernelCdf(KernelType::Tent, y1 - p + 1.0);
            worst = std::max(worst, std::abs(exact[size_t(v * size.width + u)] - fx * fy));
        }
    EXPECT_LT(worst, 1e-12);
    const uint64_t m = 1 << 20;
    const Accumulator acc = test::renderCloud(test::sampleCloud(*volume, m, 31), camera);
    const test::Comparison c = test::compareWithReference(acc, exact);
    test::report(
        "single voxel: footprint of the closed form within %.1e of the tent's CDF; "
        "MC at 1M: RMS %.3f against Eq. 13's %.3f gray levels over %zu pixels, mean "
        "z^2 %.2f",
        worst, c.rmsGray, c.predictedGray, c.occupied, c.meanSquareZ);
    EXPECT_GE(c.occupied, 9u);
    EXPECT_NEAR(c.rmsGray / c.predictedGray, 1.0, 4 * c.rmsRatioSd);
    // Nothing outside the footprint: those pixels' p is 0 and any sample
    // there would give an infinite z.
    EXPECT_EQ(c.within4, 1.0);
}

// One voxel with 99 % of the mass: the other 1 % is still estimated without
// bias, only with 1 % of the samples (z-test away from the hot footprint).
TEST(HugeDynamicRange, TheRestOfTheImageStaysUnbiased) {
    const int64_t hi = 4, hj = 5, hk = 6;
    auto rest = test::makeLumpyVolume(16, 16, 16, 5);
    double restMass = 0;
    for (float f : rest->samples()) restMass += f;
    auto volume = test::makeVolume(16, 16, 16, [&](int64_t i, int64_t j, int64_t k) {
        return i == hi && j == hj && k == hk ? float(99 * restMass) : rest->at(i, j, k);
    });
    auto hot = test::makeVolume(16, 16, 16, [&](int64_t i, int64_t j, int64_t k) {
        return i == hi && j == hj && k == hk ? 1.f : 0.f;
    });
    const ImageSize size{32, 32};
    const Camera camera = test::axisCamera(volume->info(), size);
    const std::vector<double> exact = exactAxisImage(*volume, KernelType::Tent, camera);
    const std::vector<double> footprint = exactAxisImage(*hot, KernelType::Tent, camera);
    std::vector<bool> away(exact.size());
    for (size_t i = 0; i < exact.size(); ++i) away[i] = footprint[i] == 0.0;
    const uint64_t m = 1 << 22;
    const Accumulator acc = test::renderCloud(test::sampleCloud(*volume, m, 41), camera);
    const test::Comparison c = test::compareWithReference(acc, exact, away);
    const test::Comparison all = test::compareWithReference(acc, exact);
    test::report(
        "hot voxel (99 %% of the mass): away from its footprint %zu pixels, mean z "
        "%.3f, mean z^2 %.3f, RMS %.3f against Eq. 13's %.3f gray levels; whole image "
        "RMS %.3f against %.3f",
        c.occupied, c.meanZ, c.meanSquareZ, c.rmsGray, c.predictedGray, all.rmsGray,
        all.predictedGray);
    ASSERT_GT(c.occupied, 200u);
    EXPECT_LT(std::abs(c.meanZ), 4.0 / std::sqrt(double(c.occupied)));
    EXPECT_NEAR(c.meanSquareZ, 1.0, 4 * c.meanSquareZSd);
    EXPECT_NEAR(c.rmsGray / c.predictedGray, 1.0, 4 * c.rmsRatioSd);
    // The whole image's error is that of the few hot pixels (printed above).
}

void expectAxisViewsMatch(InMemoryVolume& volume, const char* name, uint64_t seed) {
    const uint64_t m = 1 << 20;
    const PointCloud cloud = test::sampleCloud(volume, m, seed);
    for (auto [az, el] : {std::pair{0.0, 0.0}, {90.0, 0.0}, {0.0, 90.0}}) {
        SCOPED_TRACE(testing::Message() << name << " az " << az << " el " << el);
        const Camera camera = test::axisCamera(volume.info(), {32, 32}, az, el);
        const std::vector<double> exact = exactAxisImage(volume, KernelType::Tent, camera);
        const test::Comparison c =
            test::compareWithReference(test::renderCloud(cloud, camera), exact);
        test::report(
            "%s, az %.0f el %.0f: RMS %.3f against Eq. 13's %.3f gray levels, mean z^2 "
            "%.3f (sd %.3f) over %zu pixels, %.4f within 4 sd; sd of RMS / Eq. 13 %.3f",
            name, az, el, c.rmsGray, c.predictedGray, c.meanSquareZ, c.meanSquareZSd, c.occupied,
            c.within4, c.rmsRatioSd);
        ASSERT_GT(c.occupied, 30u);
        EXPECT_NEAR(c.rmsGray / c.predictedGray, 1.0, 4 * c.rmsRatioSd);
        EXPECT_NEAR(c.meanSquareZ, 1.0, 4 * c.meanSquareZSd);
        EXPECT_GE(c.within4, 1.0 - 2.0 / 1024);
    }
}

TEST(AnisotropicSpacing, OneByOneByFiveMatchesTheExactImage) {
    auto volume = test::makeLumpyVolume(16, 16, 6, 7);
    auto stretched = test::makeVolume(
        16, 16, 6, [&](int64_t i, int64_t j, int64_t k) { return volume->at(i, j, k); },
        {1.0, 1.0, 5.0});
    expectAxisViewsMatch(*stretched, "spacing 1x1x5", 51);
}

TEST(ThinVolume, OneSliceMatchesTheExactImageFaceOnAndEdgeOn) {
    auto volume = test::makeVolume(
        32, 32, 1, [](int64_t i, int64_t j, int64_t) { return float(1 + (i * 7 + j * 13) % 11); });
    expectAxisViewsMatch(*volume, "32x32x1", 61);
}

}  // namespace
}  // namespace mcvr
