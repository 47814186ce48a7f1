// The classical baselines: ray casting converges as its step shrinks,
// Siddon's traversal is exact for the box kernel, and Fourier volume
// rendering approaches the exact parallel projection with a good resampling
// filter and visibly misses it with a poor one.

#include <algorithm>
#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "core/image/image_metrics.h"
#include "core/reference/axis_projection.h"
#include "core/reference/fourier_projector.h"
#include "core/reference/numerical_image.h"
#include "core/reference/ray_caster.h"
#include "core/reference/siddon_projector.h"
#include "core/util/error.h"
#include "tests/core/reference/reference_test_views.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

using test::orbitCamera;
using test::rmsGray;

/// A Gaussian blob of standard deviation sigma voxels, off-centre: smooth
/// and, for sigma of two voxels or more, band-limited to the grid.
std::unique_ptr<InMemoryVolume> blob(double sigma, glm::dvec3 spacing = glm::dvec3(1.0)) {
    return test::makeVolume(
        24, 20, 16,
        [sigma](int64_t i, int64_t j, int64_t k) {
            const double r2 =
                (i - 13.2) * (i - 13.2) + (j - 8.7) * (j - 8.7) + (k - 7.4) * (k - 7.4);
            return float(std::exp(-0.5 * r2 / (sigma * sigma)));
        },
        spacing);
}

// Against the single-ray image it converges to (the exact line integral
// through each pixel centre, i.e. the numerical integrator with one ray),
// the error falls with the step, as O(step^2) (the midpoint rule's order on
// the piecewise-cubic line density) once the step resolves the voxels.
// Measured: 0.45, 0.20, 0.022, 0.0059, 0.0016 gray levels for steps 1 to 1/16.
TEST(RayCaster, ConvergesAsTheStepShrinks) {
    const auto volume = test::makeLumpyVolume(12, 10, 8, 3);
    const ReconstructedDensity density(*volume, KernelType::Tent);
    const Camera camera = orbitCamera(volume->info(), 30, 20, {32, 32});
    const auto centreRay = numericalImage(density, camera, {1, false});
    const auto exact = numericalImage(density, camera);
    const double centreError = rmsGray(centreRay, exact, camera.size());
    double previous = INFINITY, previousExact = INFINITY;
    uint64_t previousSamples = 0;
    for (double step : {1.0, 0.5, 0.25, 0.125, 0.0625}) {
        SCOPED_TRACE(testing::Message() << "step " << step);
        const BaselineImage image = rayCastImage(density, camera, {step});
        const double error = rmsGray(image.intensity, centreRay, camera.size());
        const double errorExact = rmsGray(image.intensity, exact, camera.size());
        EXPECT_LT(error, step <= 0.125 ? previous / 3.0 : previous);
        EXPECT_LT(errorExact, previousExact + 0.01 * centreError);
        EXPECT_GT(image.samples, previousSamples * 19 / 10);
        previous = error;
        previousExact = errorExact;
        previousSamples = image.samples;
    }
    // What is left against the exact image is the one ray per pixel.
    EXPECT_NEAR(previousExact, centreError, 0.01 * centreError);
}

// Smooth content (a Gaussian of sigma = 3 voxels, 48 x 40 pixels of 0.6
// voxels): a half-voxel step adds nothing visible, and what remains is the
// single ray's miss of the pixel integral, about (p / sigma)^2 / 24 of the
// peak. Measured 0.37 gray levels RMS, equal to the centre ray's to 0.1%.
TEST(RayCaster, OnSmoothContentOnlyTheSingleRayErrs) {
    const auto volume = blob(3.0, {1.0, 1.2, 0.9});
    const ReconstructedDensity density(*volume, KernelType::Tent);
    const Camera camera = orbitCamera(volume->info(), 0, 0, {48, 40});
    const auto exact = exactAxisImage(*volume, KernelType::Tent, camera);
    const double error =
        rmsGray(rayCastImage(density, camera, {0.5}).intensity, exact, camera.size());
    const double centre =
        rmsGray(numericalImage(density, camera, {1, false}), exact, camera.size());
    EXPECT_LT(error, 0.5);
    EXPECT_NEAR(error, centre, 0.01 * centre);
}

TEST(RayCaster, RefusesOtherKernelsAndBadSteps) {
    const auto volume = test::makeLumpyVolume(4, 4, 4);
    const Camera camera = orbitCamera(volume->info(), 0, 0, {8, 8});
    EXPECT_THROW(rayCastImage(ReconstructedDensity(*volume, KernelType::Box), camera),
                 ArgumentError);
    const ReconstructedDensity tent(*volume, KernelType::Tent);
    EXPECT_THROW(rayCastImage(tent, camera, {0.0}), ArgumentError);
    EXPECT_THROW(rayCastImage(tent, camera, {100.0}), ArgumentError);
}

// Pixels of half a voxel whose edges fall on voxel faces: every ray through
// a pixel centre sees the same voxel column as the whole pixel, so the
// centre ray's exact box integral is the pixel's, on every axis view.
TEST(Siddon, EqualsTheClosedFormForTheBoxKernel) {
    const auto volume = test::makeLumpyVolume(8, 6, 4, 11);
    const VolumeInfo& info = volume->info();
    const double zoom = info.boundingRadius() / 8.0;  // window [-8, 8]: pixels of 0.5
    const ReconstructedDensity density(*volume, KernelType::Box);
    for (auto [az, el] : {std::pair{0.0, 0.0},
                          {90.0, 0.0},
                          {180.0, 0.0},
                          {270.0, 0.0},
                          {0.0, 90.0},
                          {0.0, -90.0}}) {
        SCOPED_TRACE(testing::Message() << "az " << az << " el " << el);
        const Camera camera = orbitCamera(info, az, el, {32, 32}, zoom);
        const BaselineImage image = siddonImage(density, camera);
        const auto exact = exactAxisImage(*volume, KernelType::Box, camera);
        const double peak = *std::max_element(exact.begin(), exact.end());
        ASSERT_GT(peak, 0.0);
        for (size_t i = 0; i < exact.size(); ++i)
            ASSERT_NEAR(image.intensity[i], exact[i], 1e-12 * peak);
        EXPECT_GT(image.samples, 0u);
    }
}

// One voxel of spacing (2, 3, 4): the ray through its centre along unit d
// crosses it over min_a s_a / |d_a|.
TEST(Siddon, PathLengthIsTheChordThroughTheVoxel) {
    VolumeInfo info;
    info.dims = {1, 1, 1};
    info.spacing = {2.0, 3.0, 4.0};
    const InMemoryVolume volume(info, {5.0f});
    const ReconstructedDensity density(volume, KernelType::Box);
    for (auto [az, el] : {std::pair{37.0, 23.0}, {0.0, 0.0}, {-70.0, 50.0}}) {
        const Camera camera = orbitCamera(info, az, el, {9, 9});
        const BaselineImage image = siddonImage(density, camera);
        const glm::dvec3 d = camera.forward();
        double chord = INFINITY;
        for (int a = 0; a < 3; ++a)
            if (std::abs(d[a]) > 1e-15) chord = std::min(chord, info.spacing[a] / std::abs(d[a]));
        const double p = camera.pixelSize();
        EXPECT_NEAR(image.intensity[4 * 9 + 4], chord * p * p / 24.0, 1e-12)
            << "az " << az << " el " << el;
        // One voxel piece per ray that meets the voxel.
        const auto missed = std::count(image.intensity.begin(), image.intensity.end(), 0.0);
        EXPECT_EQ(image.samples, uint64_t(81 - missed));
    }
}

struct FourierErrors {
    double nearest, trilinear, cubic, lanczos;
};

FourierErrors fourierErrors(const InMemoryVolume& volume, const Camera& camera,
                            const std::vector<double>& exact, int padding) {
    double e[4];
    int i = 0;
    for (FourierFilter f : {FourierFilter::Nearest, FourierFilter::Trilinear, FourierFilter::Cubic,
                            FourierFilter::Lanczos}) {
        FourierOptions o;
        o.filter = f;
        o.padding = padding;
        const BaselineImage image = FourierProjector(volume, KernelType::Tent, o).project(camera);
        e[i++] = rmsGray(image.intensity, exact, camera.size());
    }
    return {e[0], e[1], e[2], e[3]};
}

// A smooth, nearly band-limited phantom (sigma 2.5 voxels), 48 x 40 pixels,
// against the closed form (front view) and the numerical integrator
// (azimuth 30, elevation 20). Measured at padding 2: nearest 9.4 and 6.0
// (ghosts), trilinear 1.1 and 2.0, cubic 0.20 and 0.20, Lanczos 0.27 and
// 0.29 gray levels RMS; padding 3 cuts cubic to 0.04 and 0.06.
TEST(FourierProjector, GoodFilterApproachesTheExactProjectionAndNearestGhosts) {
    const auto volume = blob(2.5, {1.0, 1.1, 0.9});
    const ImageSize size{48, 40};
    const Camera front = orbitCamera(volume->info(), 0, 0, size);
    const Camera oblique = orbitCamera(volume->info(), 30, 20, size);
    for (const auto& [camera, exact] :
         {std::pair{front, exactAxisImage(*volume, KernelType::Tent, front)},
          std::pair{oblique, numericalImage(*volume, KernelType::Tent, oblique)}}) {
        SCOPED_TRACE(testing::Message() << "az " << camera.view().azimuthDeg);
        const FourierErrors e = fourierErrors(*volume, camera, exact, 2);
        EXPECT_LT(e.cubic, 0.3);
        EXPECT_LT(e.lanczos, 0.4);
        EXPECT_GT(e.trilinear, 3.0 * e.cubic);
        EXPECT_GT(e.nearest, 2.0 * e.trilinear);
        EXPECT_GT(e.nearest, 4.0);
        const FourierErrors padded = fourierErrors(*volume, camera, exact, 3);
        EXPECT_LT(padded.cubic, e.cubic / 2.0);
        EXPECT_LT(padded.nearest, e.nearest);
    }
}

TEST(FourierProjector, KeepsTheMassAndRefusesPerspective) {
    const auto volume = blob(2.5);
    const FourierProjector projector(*volume, KernelType::Tent);
    const Camera camera = orbitCamera(volume->info(), 50, -30, {40, 40});
    const BaselineImage image = projector.project(camera);
    EXPECT_NEAR(std::accumulate(image.intensity.begin(), image.intensity.end(), 0.0), 1.0, 1e-3);
    EXPECT_GT(image.samples, 40u * 40u);
    ViewParams persp;
    persp.perspective = true;
    EXPECT_THROW(projector.project(Camera(volume->info(), persp, {8, 8})), ArgumentError);
    EXPECT_THROW(FourierProjector(*volume, KernelType::Tent, {FourierFilter::Cubic, 0, 3}),
                 ArgumentError);
    EXPECT_THROW(FourierProjector(*volume, KernelType::Tent, {FourierFilter::Cubic, 2, 2}),
                 ArgumentError);
    for (FourierFilter f : {FourierFilter::Nearest, FourierFilter::Trilinear, FourierFilter::Cubic,
                            FourierFilter::Lanczos})
        EXPECT_EQ(parseFourierFilter(fourierFilterName(f)), f);
    EXPECT_THROW(parseFourierFilter("sinc"), ArgumentError);
}

}  // namespace
}  // namespace mcvr
