// The numerical reference for any view: exact along each ray, measured
// against the closed form on axis views and against the project's own Monte
// Carlo renderer (an independent estimator of the same pixel integrals) in
// perspective, where no closed form exists.

#include "core/reference/numerical_image.h"

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "core/image/image_metrics.h"
#include "core/reference/axis_projection.h"
#include "core/reference/camera_rays.h"
#include "core/reference/ray_integral.h"
#include "core/reference/reference_image.h"
#include "core/render/accumulator.h"
#include "core/sampling/preprocess.h"
#include "core/util/error.h"
#include "tests/core/reference/reference_test_views.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

std::unique_ptr<InMemoryVolume> anisotropicLumps() {
    return test::makeLumpyVolume(10, 8, 6, 5, glm::dvec3(1.0, 1.5, 2.5));
}

using test::orbitCamera;
using test::rmsGray;

struct Axis {
    double az, el;
};
constexpr Axis kAxisViews[] = {{0, 0}, {90, 0}, {180, 0}, {270, 0}, {0, 90}, {0, -90}};

// Random integer voxels (the hardest content: every voxel a step) on an
// anisotropic grid, 40 x 32 pixels of about 0.6 voxels, cropped a little.
// Measured (gray levels RMS): tent, plain N = 4, 8, 16: 0.037, 0.012, 0.003
// at worst over the six axis views; B-spline, N = 4 extrapolated: 0.0004.
TEST(NumericalImage, MatchesTheClosedFormOnAxisViews) {
    const auto volume = anisotropicLumps();
    const ImageSize size{40, 32};
    const ReconstructedDensity tent(*volume, KernelType::Tent);
    const ReconstructedDensity bspline(*volume, KernelType::BSpline);
    for (const Axis& a : kAxisViews) {
        SCOPED_TRACE(testing::Message() << "az " << a.az << " el " << a.el);
        const Camera camera = orbitCamera(volume->info(), a.az, a.el, size, 1.2);
        const auto exactTent = exactAxisImage(*volume, KernelType::Tent, camera);
        const double coarse = rmsGray(numericalImage(tent, camera, {4}), exactTent, size);
        const double fine = rmsGray(numericalImage(tent, camera, {16}), exactTent, size);
        EXPECT_LT(fine, 0.005);
        EXPECT_NEAR(coarse / fine, 16.0, 6.0);  // the midpoint rule's h^2
        const auto exactSpline = exactAxisImage(*volume, KernelType::BSpline, camera);
        EXPECT_LT(rmsGray(numericalImage(bspline, camera), exactSpline, size), 0.001);
    }
}

// Oblique views, against the integrator itself at N = 32: extrapolation
// removes most of the h^2 error where the kinks cross the pixels at all
// angles, and little where they are nearly parallel to the pixel edges
// (azimuth 5, elevation 2). Measured at 40 x 32: tent N = 4 plain 0.016,
// extrapolated 0.0004 (near-axis 0.035 and 0.012); B-spline 0.0001. At the
// 20 x 16 run here (pixels of 1.2 voxels): tent extrapolated 0.0036
// (near-axis 0.090 and 0.060).
TEST(NumericalImage, ExtrapolationPaysOnObliqueViews) {
    const auto volume = anisotropicLumps();
    const ImageSize size{20, 16};
    for (KernelType k : {KernelType::Tent, KernelType::BSpline})
        for (const Axis& a : {Axis{33, 21}, Axis{-61, 47}, Axis{5, 2}}) {
            SCOPED_TRACE(testing::Message() << kernelName(k) << " az " << a.az << " el " << a.el);
            const ReconstructedDensity density(*volume, k);
            const Camera camera = orbitCamera(volume->info(), a.az, a.el, size, 1.2);
            const auto fine = numericalImage(density, camera, {32});
            const double plain = rmsGray(numericalImage(density, camera, {4, false}), fine, size);
            const double extrapolated = rmsGray(numericalImage(density, camera), fine, size);
            if (a.az == 5) {
                EXPECT_LT(extrapolated, plain) << "plain " << plain;
            } else {
                EXPECT_LT(extrapolated, 0.006);
                EXPECT_LT(extrapolated, plain / 4.0) << "plain " << plain;
            }
        }
}

// The box's ray integral jumps at voxel faces: O(1/N) error with no
// regular leading term, so no extrapolation. Measured: N = 4 1.3 to 1.8,
// N = 32 0.17 to 0.19 gray levels RMS on this content.
TEST(NumericalImage, ConvergesToTheClosedFormForTheBox) {
    const auto volume = anisotropicLumps();
    const ImageSize size{40, 32};
    const ReconstructedDensity density(*volume, KernelType::Box);
    for (const Axis& a : {kAxisViews[0], kAxisViews[1], kAxisViews[4]}) {
        SCOPED_TRACE(testing::Message() << "az " << a.az << " el " << a.el);
        const Camera camera = orbitCamera(volume->info(), a.az, a.el, size, 1.2);
        const auto exact = exactAxisImage(*volume, KernelType::Box, camera);
        const double coarse = rmsGray(numericalImage(density, camera, {4}), exact, size);
        const double fine = rmsGray(numericalImage(density, camera, {32}), exact, size);
        EXPECT_LT(fine, coarse / 5.0) << "N = 4: " << coarse << ", N = 32: " << fine;
        EXPECT_LT(fine, 0.25);
    }
}

TEST(NumericalImage, SumsToOneWhenTheSupportIsFramed) {
    const auto volume = anisotropicLumps();
    for (KernelType k : {KernelType::Box, KernelType::Tent, KernelType::BSpline}) {
        const auto image =
            numericalImage(*volume, k, orbitCamera(volume->info(), 33, 21, {30, 30}));
        const double sum = std::accumulate(image.begin(), image.end(), 0.0);
        // The midpoint rule's error over the whole image: O(h^2) for the
        // continuous kernels, O(h) for the box.
        EXPECT_NEAR(sum, 1.0, k == KernelType::Box ? 2e-3 : 2e-5) << kernelName(k);
    }
}

/// Simpson's rule on f(c(t)) through the generic (slow) kernel sum.
double simpsonAlongRay(const ReconstructedDensity& d, const CellRay& ray, int intervals) {
    const double h = (ray.tMax - ray.tMin) / intervals;
    double sum = 0.0;
    for (int i = 0; i <= intervals; ++i) {
        const double t = ray.tMin + i * h;
        const double w = (i == 0 || i == intervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        const double f = d.density(ray.origin + t * ray.direction);
        sum += w * f * (ray.depthWeighted ? t * t : 1.0);
    }
    return sum * h / 3.0;
}

// The cell walk with Gauss-Legendre per cell against brute-force quadrature
// of the kernel sum itself, for oblique rays in both parametrizations.
TEST(RayIntegral, IsExactForEachKernel) {
    const auto volume = anisotropicLumps();
    for (KernelType k : {KernelType::Tent, KernelType::BSpline}) {
        const ReconstructedDensity density(*volume, k);
        for (bool perspective : {false, true}) {
            ViewParams view;
            view.azimuthDeg = 27;
            view.elevationDeg = -14;
            view.perspective = perspective;
            view.fovDeg = 50;
            view.distance = 2.0;
            const CameraRays rays(Camera(volume->info(), view, {16, 16}), density);
            for (glm::dvec2 at :
                 {glm::dvec2(8.3, 7.1), glm::dvec2(5.6, 9.9), glm::dvec2(10.2, 4.4)}) {
                SCOPED_TRACE(testing::Message()
                             << kernelName(k) << (perspective ? " persp" : " ortho") << " at "
                             << at.x << ", " << at.y);
                CellRay ray;
                ASSERT_TRUE(rays.ray(at, &ray));
                uint64_t segments = 0;
                const double exact = integrateRay(density, ray, &segments);
                const double brute = simpsonAlongRay(density, ray, 200000);
                EXPECT_NEAR(exact, brute, 1e-7 * brute);
                EXPECT_GT(segments, 5u);
            }
        }
    }
}

/// I per pixel from the project's Monte Carlo sampler and renderer.
std::vector<float> monteCarloImage(InMemoryVolume& volume, const Camera& camera, uint64_t m) {
    PreprocessOptions o;
    o.samples = m;
    o.positions = PositionEncoding::Float32;
    o.seed = 77;
    const PointCloud cloud = preprocess(volume, o);
    Accumulator acc(camera.size());
    acc.add(cloud.header(), cloud.positions(), camera);
    return acc.intensity();
}

// Pyramids instead of prisms: the share of the mass inside the frustum and
// each pixel's value agree with an independent Monte Carlo estimate, for an
// eye outside the volume whose frustum cuts it and for an eye inside it.
TEST(NumericalImage, PerspectiveAgreesWithMonteCarlo) {
    auto lumps = test::makeLumpyVolume(16, 12, 10, 9);
    VolumeInfo info = lumps->info();
    info.spacing = glm::dvec3(1.0, 1.2, 0.8);
    InMemoryVolume volume(info,
                          std::vector<float>(lumps->samples().begin(), lumps->samples().end()));
    const uint64_t m = uint64_t(1) << 22;
    for (double distance : {1.6, 0.3}) {
        SCOPED_TRACE(testing::Message() << "eye at " << distance << " R");
        ViewParams view;
        view.azimuthDeg = 20;
        view.elevationDeg = 15;
        view.perspective = true;
        view.fovDeg = 40;
        view.distance = distance;
        const Camera camera(info, view, {24, 20});
        const std::vector<double> exact = numericalImage(volume, KernelType::Tent, camera);
        const std::vector<float> mc = monteCarloImage(volume, camera, m);

        const double share = std::accumulate(exact.begin(), exact.end(), 0.0);
        const double counted = std::accumulate(mc.begin(), mc.end(), 0.0);
        EXPECT_GT(share, 0.03);
        EXPECT_LT(share, 0.9);  // the frustum really cuts the volume
        EXPECT_NEAR(share, counted, 4.0 * std::sqrt(share * (1 - share) / double(m)));

        // As in monte_carlo_versus_exact_test: z ~ N(0, 1) where pixels expect
        // 10 or more samples, so sum z^2 / n is 1 within a few sqrt(2 / n).
        const std::vector<double> z = zScores(mc, exact, m);
        double chi2 = 0;
        int n = 0;
        for (size_t i = 0; i < z.size(); ++i)
            if (exact[i] * double(m) >= 10) chi2 += z[i] * z[i], ++n;
        ASSERT_GT(n, 200);
        EXPECT_NEAR(chi2 / n, 1.0, 0.3);
        EXPECT_GE(fractionWithin(z, 4.5), 1.0 - 1.0 / double(z.size()));
    }
}

TEST(ReferenceImage, UsesTheClosedFormExactlyWhereItApplies) {
    const auto volume = anisotropicLumps();
    const Camera axis = orbitCamera(volume->info(), 90, 0, {20, 20});
    const Camera oblique = orbitCamera(volume->info(), 30, 20, {20, 20});
    EXPECT_TRUE(closedFormApplies(axis));
    EXPECT_FALSE(closedFormApplies(oblique));
    const ReferenceImage a = referenceImage(*volume, KernelType::Tent, axis);
    EXPECT_TRUE(a.closedForm);
    EXPECT_EQ(a.intensity, exactAxisImage(*volume, KernelType::Tent, axis));
    const ReferenceImage o = referenceImage(*volume, KernelType::Tent, oblique);
    EXPECT_FALSE(o.closedForm);
    EXPECT_EQ(o.intensity, numericalImage(*volume, KernelType::Tent, oblique));
}

TEST(ReconstructedDensity, RefusesWhatIsNotADensity) {
    VolumeInfo info;
    info.dims = {2, 2, 1};
    info.name = "bad";
    EXPECT_THROW(ReconstructedDensity(InMemoryVolume(info, {1, -2, 0, 0}), KernelType::Tent),
                 VolumeError);
    EXPECT_THROW(ReconstructedDensity(InMemoryVolume(info, {1, NAN, 0, 0}), KernelType::Tent),
                 VolumeError);
    EXPECT_THROW(ReconstructedDensity(InMemoryVolume(info, {0, 0, 0, 0}), KernelType::Box),
                 VolumeError);
    const auto volume = anisotropicLumps();
    EXPECT_THROW(
        numericalImage(*volume, KernelType::Tent, orbitCamera(volume->info(), 0, 0, {8, 8}), {0}),
        ArgumentError);
}

}  // namespace
}  // namespace mcvr
