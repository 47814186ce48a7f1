// End to end over preprocessing, the normal pass and the weighted
// accumulator: shaded and depth-cued images are unbiased estimates of the
// numerically integrated reference, pixel by pixel (z-test), with an RMS
// error equal to the one they predict for themselves; and for a radially
// symmetric density lit by one white light every channel sums to 1/4,
// whatever the light's direction.

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/image/image_quantization.h"
#include "core/render/weighted_accumulator.h"
#include "core/sampling/preprocess.h"
#include "core/shading/normal_pass.h"
#include "core/shading/shaded_axis_reference.h"
#include "core/shading/shading_table.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

PointCloud shadedCloud(InMemoryVolume& volume, KernelType kernel, uint64_t samples, uint64_t seed) {
    PreprocessOptions o;
    o.kernel = kernel;
    o.samples = samples;
    o.seed = seed;
    PointCloud cloud = preprocess(volume, o);
    addNormals(cloud, volume);
    return cloud;
}

WeightedAccumulator render(const PointCloud& cloud, const Camera& camera, const ShadingScene& scene,
                           int channels) {
    const ShadingTable table(scene);
    WeightedAccumulator acc(camera.size(), channels);
    const auto normals = cloud.attribute(*cloud.findAttribute(kNormalAttribute));
    acc.add(cloud.header(), cloud.positions(), normals, camera,
            {channels == 3 ? &table : nullptr, scene.depthCue});
    return acc;
}

// For n uniform on the sphere, E[max(0, n . w)] = (1 / 4 pi) * 2 pi * the
// integral of mu over [0, 1] = 1/4, for every unit w. A radially symmetric
// density has radial normals whose density-weighted directions are uniform,
// so with one white light, no ambient and the whole volume in the frame each
// channel's image sums to (1/M) sum_k max(0, n_k . w), an estimate of 1/4
// with standard deviation sqrt((1/6 - 1/16) / M) = 0.3227 / sqrt(M).
TEST(ShadedEstimator, RadialDensityUnderOneWhiteLightSumsToAQuarter) {
    auto volume = test::makeVolume(48, 48, 48, [](int64_t i, int64_t j, int64_t k) {
        const double x = i - 23.5, y = j - 23.5, z = k - 23.5;
        return float(std::exp(-(x * x + y * y + z * z) / (2 * 36.0)));
    });
    const uint64_t m = uint64_t(1) << 20;
    const PointCloud cloud = shadedCloud(*volume, KernelType::Tent, m, 41);
    const Camera camera(volume->info(), {30.0, 20.0}, {32, 32});
    const double sd = std::sqrt(1.0 / 6.0 - 1.0 / 16.0) / std::sqrt(double(m));
    std::vector<glm::dvec3> directions = {{1, 0, 0},  {0, 1, 0},  {0, 0, 1}, {-1, 0, 0},
                                          {0, -1, 0}, {0, 0, -1}, {1, 1, 1}, {-1, 2, -3}};
    std::mt19937_64 rng(42);
    std::normal_distribution<double> g;
    for (int i = 0; i < 12; ++i) directions.push_back({g(rng), g(rng), g(rng)});
    double worst = 0.0;
    for (const glm::dvec3& w : directions) {
        ShadingScene scene;
        scene.lights = {{w, glm::dvec3(1.0)}};
        const WeightedAccumulator acc = render(cloud, camera, scene, 3);
        ASSERT_EQ(acc.total(), m);
        for (int c = 0; c < 3; ++c) {
            double sum = 0.0;
            for (size_t i = size_t(c); i < acc.sums().size(); i += 3) sum += acc.sums()[i];
            sum /= double(m);
            worst = std::max(worst, std::abs(sum - 0.25) / sd);
            // 4.5 sd: 20 directions of one cloud; the grid's own anisotropy
            // (central differences of a sampled Gaussian) adds far less.
            EXPECT_NEAR(sum, 0.25, 4.5 * sd)
                << "light toward " << w.x << ", " << w.y << ", " << w.z;
        }
    }
    std::printf("shaded sums over %zu light directions: worst |sum - 1/4| = %.2f sd (sd %.2e)\n",
                directions.size(), worst, sd);
}

/// A smooth anisotropic blob with some noise, so that normals vary.
std::unique_ptr<InMemoryVolume> blob() {
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<float> noise(0.0f, 0.3f);
    return test::makeVolume(
        16, 14, 12,
        [&](int64_t i, int64_t j, int64_t k) {
            const double r2 =
                (i - 8.5) * (i - 8.5) / 16 + (j - 6.0) * (j - 6.0) / 9 + (k - 5.5) * (k - 5.5) / 12;
            return float(std::exp(-r2)) + noise(rng);
        },
        glm::dvec3(1.0, 1.2, 0.9));
}

struct Case {
    const char* name;
    KernelType kernel;
    double azimuth, elevation;
    int channels;
    bool twoSided;
    glm::dvec3 ambient;
    DepthCue cue;
};

TEST(ShadedEstimator, UnbiasedAgainstTheIntegratedReference) {
    auto volume = blob();
    const uint64_t m = uint64_t(1) << 20;
    const ImageSize size{24, 20};
    const Case cases[] = {
        {"shaded, default lights", KernelType::Tent, 0, 0, 3, false, glm::dvec3(0.0), {}},
        {"two-sided, ambient, linear depth",
         KernelType::Box,
         90,
         0,
         3,
         true,
         glm::dvec3(0.1, 0.0, 0.2),
         {DepthCueKind::Linear, 1.0}},
        {"shaded, exponential depth",
         KernelType::BSpline,
         0,
         90,
         3,
         false,
         glm::dvec3(0.0),
         {DepthCueKind::Exponential, 1.5}},
        {"depth-cued X-ray",
         KernelType::Tent,
         180,
         0,
         1,
         false,
         glm::dvec3(0.0),
         {DepthCueKind::Linear, 1.0}},
    };
    uint64_t seed = 200;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const PointCloud cloud = shadedCloud(*volume, c.kernel, m, ++seed);
        ShadingScene scene;
        scene.lights = defaultLights();
        scene.twoSided = c.twoSided;
        scene.ambient = c.ambient;
        scene.depthCue = c.cue;
        ViewParams view;
        view.azimuthDeg = c.azimuth;
        view.elevationDeg = c.elevation;
        view.zoom = 1.3;  // crop a little: samples outside still count in M
        const Camera camera(volume->info(), view, size);
        const WeightedAccumulator acc = render(cloud, camera, scene, c.channels);
        const WeightedReference ref = shadedAxisImage(*volume, c.kernel, camera, scene, c.channels);
        const std::vector<float> image = acc.intensity();

        // Per pixel and channel z = (I - mean) / sqrt(var / M), var from the
        // reference's moments; where 10 or more samples are expected, z^2
        // averages 1 (sd about sqrt(3 / n), under 0.1 here).
        double z2 = 0.0, err2 = 0.0, var = 0.0, bias = 0.0;
        int occupied = 0, outliers = 0;
        for (size_t i = 0; i < image.size(); ++i) {
            const double v = ref.variance(i, double(m));
            const double d = image[i] - ref.mean[i];
            err2 += d * d;
            var += v;
            bias += d;
            if (v > 0.0 && std::abs(d) > 4.0 * std::sqrt(v)) ++outliers;
            if (ref.mean[i] * double(m) < 10.0 || v <= 0.0) continue;
            z2 += d * d / v;
            ++occupied;
        }
        const double n = double(image.size()), scale = grayScale(size);
        const double rms = std::sqrt(err2 / n) * scale, predicted = std::sqrt(var / n) * scale;
        std::printf(
            "%s: RMS error %.3f gray levels, predicted by the reference %.3f, by the "
            "image itself %.3f; mean z^2 %.3f over %d values\n",
            c.name, rms, predicted, estimatedRmsGray(acc), z2 / occupied, occupied);
        ASSERT_GT(occupied, 300);
        EXPECT_NEAR(z2 / occupied, 1.0, 0.4);
        EXPECT_LE(outliers, 1);  // |z| > 4 has probability 6e-5 per value
        EXPECT_NEAR(rms / predicted, 1.0, 0.2);
        EXPECT_NEAR(rms / estimatedRmsGray(acc), 1.0, 0.2);
        EXPECT_NEAR(estimatedRmsGray(acc) / predicted, 1.0, 0.05);
        EXPECT_LT(std::abs(bias / n) * scale, 5 * predicted / std::sqrt(n));
    }
}

}  // namespace
}  // namespace mcvr
