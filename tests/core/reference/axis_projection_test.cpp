#include "core/reference/axis_projection.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "core/util/error.h"

namespace mcvr {
namespace {

constexpr KernelType kKernels[] = {KernelType::Box, KernelType::Tent, KernelType::BSpline};

InMemoryVolume randomVolume(std::array<int64_t, 3> dims, glm::dvec3 spacing, uint64_t seed) {
    VolumeInfo info;
    info.dims = dims;
    info.spacing = spacing;
    info.name = "random";
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> density(0.0f, 1.0f);
    std::vector<float> samples(size_t(info.voxelCount()));
    for (float& f : samples) f = density(rng);
    return InMemoryVolume(info, std::move(samples));
}

Camera axisCamera(const VolumeInfo& info, double az, double el, ImageSize size, double zoom) {
    ViewParams view;
    view.azimuthDeg = az;
    view.elevationDeg = el;
    view.zoom = zoom;
    return Camera(info, view, size);
}

/// Break points of the piecewise-polynomial kernel, in voxels from its centre.
std::vector<double> kernelKnots(KernelType k) {
    switch (k) {
        case KernelType::Box:
            return {-0.5, 0.5};
        case KernelType::Tent:
            return {-1, 0, 1};
        case KernelType::BSpline:
            return {-2, -1, 0, 1, 2};
    }
    return {};
}

/// Brute-force reference, independent of the separable formula: cut space
/// along each world axis at every kernel knot and every pixel boundary (found
/// through Camera::project only), integrate the density over each cell with
/// 3-point Gauss-Legendre per axis on kernelPdf (exact for these
/// piecewise polynomials), and give each cell to the pixel its centre
/// projects into. The normalizer is the same quadrature over all cells.
std::vector<double> bruteForceImage(const InMemoryVolume& volume, KernelType kernel,
                                    const Camera& camera) {
    const VolumeInfo& info = volume.info();
    const ImageSize size = camera.size();
    const glm::dvec2 origin = camera.project(glm::dvec3(0.0));
    static const double kNode[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
    static const double kWeight[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};

    // Per axis: cell edges, and per cell and voxel the kernel's integral over the cell.
    std::vector<double> edges[3];
    std::vector<std::vector<double>> cellWeight[3];
    for (int a = 0; a < 3; ++a) {
        const int64_t n = info.dims[size_t(a)];
        const double s = info.spacing[a], half = 0.5 * double(n) * s;
        auto centre = [&](int64_t i) { return (double(i) + 0.5) * s - half; };
        for (int64_t i = 0; i < n; ++i)
            for (double t : kernelKnots(kernel)) edges[a].push_back(centre(i) + t * s);
        glm::dvec3 unit(0.0);
        unit[a] = 1.0;
        const glm::dvec2 step = camera.project(unit) - origin;
        const double lo = edges[a].front(), hi = edges[a].back();
        auto addBoundaries = [&](double o, double d, int count) {
            if (std::abs(d) < 1e-12) return;
            for (int b = 0; b <= count; ++b) {
                const double x = (b - o) / d;
                if (x > lo && x < hi) edges[a].push_back(x);
            }
        };
        addBoundaries(origin.x, step.x, size.width);
        addBoundaries(origin.y, step.y, size.height);
        std::sort(edges[a].begin(), edges[a].end());
        edges[a].erase(std::unique(edges[a].begin(), edges[a].end()), edges[a].end());
        for (size_t c = 0; c + 1 < edges[a].size(); ++c) {
            const double x0 = edges[a][c], x1 = edges[a][c + 1];
            std::vector<double> w(size_t(n), 0.0);
            for (int g = 0; g < 3; ++g) {
                const double x = 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * kNode[g];
                for (int64_t i = 0; i < n; ++i)
                    w[size_t(i)] +=
                        0.5 * (x1 - x0) * kWeight[g] * kernelPdf(kernel, (x - centre(i)) / s);
            }
            cellWeight[a].push_back(std::move(w));
        }
    }

    std::vector<double> image(size_t(size.pixels()), 0.0);
    double total = 0.0;
    const auto& [nx, ny, nz] = info.dims;
    for (size_t cz = 0; cz < cellWeight[2].size(); ++cz)
        for (size_t cy = 0; cy < cellWeight[1].size(); ++cy)
            for (size_t cx = 0; cx < cellWeight[0].size(); ++cx) {
                double mass = 0.0;
                for (int64_t k = 0; k < nz; ++k)
                    for (int64_t j = 0; j < ny; ++j) {
                        const double wyz =
                            cellWeight[1][cy][size_t(j)] * cellWeight[2][cz][size_t(k)];
                        for (int64_t i = 0; i < nx; ++i)
                            mass += volume.at(i, j, k) * cellWeight[0][cx][size_t(i)] * wyz;
                    }
                total += mass;
                const glm::dvec3 mid(0.5 * (edges[0][cx] + edges[0][cx + 1]),
                                     0.5 * (edges[1][cy] + edges[1][cy + 1]),
                                     0.5 * (edges[2][cz] + edges[2][cz + 1]));
                const glm::dvec2 xy = camera.project(mid);
                if (xy.x >= 0 && xy.x < size.width && xy.y >= 0 && xy.y < size.height)
                    image[size_t(std::floor(xy.y) * size.width + std::floor(xy.x))] += mass;
            }
    for (double& v : image) v /= total;
    return image;
}

struct View {
    double az, el;
};
constexpr View kViews[] = {{0, 0}, {90, 0}, {180, 0}, {0, 90}, {270, 0}, {0, -90}};

TEST(ExactAxisImage, SumsToOneWhenTheWholeSupportIsFramed) {
    const InMemoryVolume volume = randomVolume({3, 4, 5}, {1.0, 0.8, 1.3}, 1);
    for (KernelType k : kKernels)
        for (const View& v : kViews) {
            SCOPED_TRACE(testing::Message() << kernelName(k) << " az " << v.az << " el " << v.el);
            const auto image =
                exactAxisImage(volume, k, axisCamera(volume.info(), v.az, v.el, {24, 20}, 0.5));
            EXPECT_NEAR(std::accumulate(image.begin(), image.end(), 0.0), 1.0, 1e-12);
            EXPECT_GE(*std::min_element(image.begin(), image.end()), 0.0);
        }
}

TEST(ExactAxisImage, EqualsBruteForceIntegration) {
    const InMemoryVolume volume = randomVolume({3, 4, 5}, {1.0, 0.8, 1.3}, 2);
    struct Frame {
        ImageSize size;
        double zoom;
    };
    // Framed whole, and cropped so that the window cuts the support.
    const Frame frames[] = {{{9, 7}, 0.7}, {{6, 8}, 1.6}};
    for (KernelType k : kKernels)
        for (const View& v : {kViews[0], kViews[1], kViews[2], kViews[3]})
            for (const Frame& f : frames) {
                SCOPED_TRACE(testing::Message() << kernelName(k) << " az " << v.az << " el " << v.el
                                                << " zoom " << f.zoom);
                const Camera camera = axisCamera(volume.info(), v.az, v.el, f.size, f.zoom);
                const auto exact = exactAxisImage(volume, k, camera);
                const auto brute = bruteForceImage(volume, k, camera);
                ASSERT_EQ(exact.size(), brute.size());
                double worst = 0.0;
                for (size_t i = 0; i < exact.size(); ++i)
                    worst = std::max(worst, std::abs(exact[i] - brute[i]));
                EXPECT_LT(worst, 1e-6);
                EXPECT_GT(*std::max_element(exact.begin(), exact.end()), 0.01);
            }
}

/// The tent's integral over [a, b] voxels from its centre, by hand.
double tentIntegral(double a, double b) {
    auto cdf = [](double t) {
        if (t <= -1) return 0.0;
        if (t >= 1) return 1.0;
        return t < 0 ? 0.5 * (1 + t) * (1 + t) : 1 - 0.5 * (1 - t) * (1 - t);
    };
    return cdf(b) - cdf(a);
}

TEST(ExactAxisImage, SingleCentreVoxelGivesTheSeparableTentImage) {
    // 3 x 3 x 3 voxels, only the centre one dense; x spacing 2, y and z 1.
    VolumeInfo info;
    info.dims = {3, 3, 3};
    info.spacing = {2.0, 1.0, 1.0};
    std::vector<float> samples(27, 0.0f);
    samples[13] = 5.0f;
    const InMemoryVolume volume(info, samples);
    // 8 x 8 pixels of 0.5 over [-2, 2]: R = 2.
    const double zoom = info.boundingRadius() / 2.0;
    // x (spacing 2): 1/32, 3/32, 5/32, 7/32, 7/32, ...; y: 0, 0, 1/8, 3/8, 3/8, 1/8, 0, 0.
    const double wx[8] = {1.0 / 32, 3.0 / 32, 5.0 / 32, 7.0 / 32,
                          7.0 / 32, 5.0 / 32, 3.0 / 32, 1.0 / 32};
    double wy[8];
    for (int t = 0; t < 8; ++t) wy[t] = tentIntegral(-2 + 0.5 * t, -1.5 + 0.5 * t);
    EXPECT_DOUBLE_EQ(wy[2], 1.0 / 8);
    EXPECT_DOUBLE_EQ(wy[3], 3.0 / 8);
    for (int t = 0; t < 8; ++t)
        EXPECT_DOUBLE_EQ(wx[t], tentIntegral((-2 + 0.5 * t) / 2, (-1.5 + 0.5 * t) / 2));

    const auto front =
        exactAxisImage(volume, KernelType::Tent, axisCamera(info, 0, 0, {8, 8}, zoom));
    const auto top =
        exactAxisImage(volume, KernelType::Tent, axisCamera(info, 0, 90, {8, 8}, zoom));
    const auto side =
        exactAxisImage(volume, KernelType::Tent, axisCamera(info, 90, 0, {8, 8}, zoom));
    for (int v = 0; v < 8; ++v)
        for (int u = 0; u < 8; ++u) {
            SCOPED_TRACE(testing::Message() << "pixel " << u << ", " << v);
            // Front: columns along x, rows along y. Top: rows along z (spacing 1).
            // Side: columns along -z, rows along y: both spacing 1.
            EXPECT_NEAR(front[size_t(v * 8 + u)], wx[u] * wy[v], 1e-15);
            EXPECT_NEAR(top[size_t(v * 8 + u)], wx[u] * wy[v], 1e-15);
            EXPECT_NEAR(side[size_t(v * 8 + u)], wy[u] * wy[v], 1e-15);
        }
}

TEST(ExactAxisImage, OrientationFollowsTheCamera) {
    // One dense voxel in the +x +y +z corner of a 2 x 2 x 2 volume, box kernel:
    // its mass fills exactly one quadrant of the image.
    VolumeInfo info;
    info.dims = {2, 2, 2};
    std::vector<float> samples(8, 0.0f);
    samples[7] = 1.0f;
    const InMemoryVolume volume(info, samples);
    struct Case {
        double az, el;
        bool right, top;  // where the corner shows
    };
    const Case cases[] = {
        {0, 0, true, true},     // right = +x, up = +y
        {90, 0, false, true},   // right = -z
        {180, 0, false, true},  // right = -x
        {270, 0, true, true},   // right = +z
        {0, 90, true, true},    // right = +x, up = +z
        {0, -90, true, false},  // right = +x, up = -z
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(testing::Message() << "az " << c.az << " el " << c.el);
        const auto image =
            exactAxisImage(volume, KernelType::Box, axisCamera(info, c.az, c.el, {4, 4}, 1.0));
        double quadrant = 0.0;
        for (int v = 0; v < 4; ++v)
            for (int u = 0; u < 4; ++u)
                if ((u >= 2) == c.right && (v < 2) == c.top) quadrant += image[size_t(v * 4 + u)];
        EXPECT_NEAR(quadrant, 1.0, 1e-12);
    }
}

TEST(ExactAxisImage, RejectsViewsItCannotIntegrate) {
    const InMemoryVolume volume = randomVolume({3, 4, 5}, {1, 1, 1}, 3);
    const VolumeInfo& info = volume.info();
    for (const View& v : {View{45, 0}, View{0, 30}, View{30, 90}, View{90, 10}}) {
        SCOPED_TRACE(testing::Message() << "az " << v.az << " el " << v.el);
        EXPECT_THROW(
            exactAxisImage(volume, KernelType::Tent, axisCamera(info, v.az, v.el, {8, 8}, 1)),
            ArgumentError);
    }
    ViewParams persp;
    persp.perspective = true;
    EXPECT_THROW(exactAxisImage(volume, KernelType::Tent, Camera(info, persp, {8, 8})),
                 ArgumentError);
    // Within the tolerance an almost-axis view is accepted.
    EXPECT_NO_THROW(
        exactAxisImage(volume, KernelType::Tent, axisCamera(info, 1e-12, 0, {8, 8}, 1)));
}

TEST(ExactAxisImage, RejectsSamplesThatAreNotDensities) {
    VolumeInfo info;
    info.dims = {2, 2, 1};
    info.name = "bad";
    const Camera camera = axisCamera(info, 0, 0, {4, 4}, 1);
    EXPECT_THROW(exactAxisImage(InMemoryVolume(info, {1, 2, -1, 0}), KernelType::Tent, camera),
                 VolumeError);
    EXPECT_THROW(exactAxisImage(InMemoryVolume(info, {1, 2, NAN, 0}), KernelType::Tent, camera),
                 VolumeError);
    EXPECT_THROW(exactAxisImage(InMemoryVolume(info, {0, 0, 0, 0}), KernelType::Tent, camera),
                 VolumeError);
}

}  // namespace
}  // namespace mcvr
