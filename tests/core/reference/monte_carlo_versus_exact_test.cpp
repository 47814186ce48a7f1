// End to end over the render room: points drawn from the reconstructed
// density (voxel by its mass, offset by the kernel), counted by the
// Accumulator, compared with the exact image per pixel by a z-test.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/image/image_metrics.h"
#include "core/image/image_quantization.h"
#include "core/reference/axis_projection.h"
#include "core/render/accumulator.h"

namespace mcvr {
namespace {

InMemoryVolume blobVolume() {
    VolumeInfo info;
    info.dims = {12, 10, 8};
    info.spacing = {1.0, 1.2, 0.9};
    info.name = "blob";
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<float> noise(0.0f, 0.5f);
    std::vector<float> samples;
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 10; ++j)
            for (int i = 0; i < 12; ++i) {
                const double r2 =
                    (i - 7.0) * (i - 7.0) + (j - 4.0) * (j - 4.0) + (k - 3.0) * (k - 3.0);
                samples.push_back(float(std::exp(-r2 / 8.0)) + noise(rng));
            }
    return InMemoryVolume(info, std::move(samples));
}

/// m voxel-index positions drawn from the density of `volume` with `kernel`.
std::vector<glm::dvec3> drawSamples(const InMemoryVolume& volume, KernelType kernel, uint64_t m,
                                    uint64_t seed) {
    const auto s = volume.samples();
    std::discrete_distribution<int64_t> voxel(s.begin(), s.end());
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::mt19937_64 rng(seed);
    const auto& d = volume.info().dims;
    std::vector<glm::dvec3> out(m);
    for (auto& p : out) {
        const int64_t v = voxel(rng);
        const glm::dvec3 centre(double(v % d[0]), double(v / d[0] % d[1]),
                                double(v / (d[0] * d[1])));
        for (int a = 0; a < 3; ++a) {
            double u[4];
            for (double& x : u) x = unit(rng);
            p[a] = centre[a] + kernelOffset(kernel, u);
        }
    }
    return out;
}

CloudHeader headerFor(const InMemoryVolume& volume, KernelType kernel, PositionEncoding e,
                      uint64_t m) {
    CloudHeader h;
    h.volume = volume.info();
    h.kernel = kernel;
    h.positions = e;
    h.sampleCount = m;
    const double r = kernelRadius(kernel);
    h.frame.lo = glm::dvec3(-r);
    h.frame.hi =
        glm::dvec3(double(h.volume.dims[0]), double(h.volume.dims[1]), double(h.volume.dims[2])) -
        1.0 + r;
    return h;
}

TEST(MonteCarloVersusExact, PixelsPassAZTestAgainstTheExactImage) {
    const InMemoryVolume volume = blobVolume();
    const uint64_t m = 1 << 20;
    const ImageSize size{24, 20};
    struct Case {
        KernelType kernel;
        PositionEncoding encoding;
        double az, el;
    };
    const Case cases[] = {
        {KernelType::Tent, PositionEncoding::UNorm16, 0, 0},
        {KernelType::Tent, PositionEncoding::Float32, 90, 0},
        {KernelType::Box, PositionEncoding::UNorm16, 180, 0},
        {KernelType::BSpline, PositionEncoding::Float32, 0, 90},
    };
    uint64_t seed = 100;
    for (const Case& c : cases) {
        SCOPED_TRACE(testing::Message() << kernelName(c.kernel) << " " << encodingName(c.encoding)
                                        << " az " << c.az << " el " << c.el);
        const std::vector<glm::dvec3> points = drawSamples(volume, c.kernel, m, ++seed);
        PointCloud cloud(headerFor(volume, c.kernel, c.encoding, m));
        for (uint64_t k = 0; k < m; ++k) cloud.set(k, points[k]);

        ViewParams view;
        view.azimuthDeg = c.az;
        view.elevationDeg = c.el;
        view.zoom = 1.3;  // crop a little: samples outside still count in M
        const Camera camera(volume.info(), view, size);
        Accumulator acc(size);
        acc.add(cloud.header(), cloud.positions(), camera);
        const std::vector<double> exact = exactAxisImage(volume, c.kernel, camera);
        const std::vector<float> image = acc.intensity();

        // Pixels the volume reaches (at least 10 expected samples): z close
        // to N(0, 1). sum z^2 / n has mean 1 and, at ~10 samples a pixel,
        // sd about sqrt(3 / n) < 0.12 here: the bounds are over 3 sd.
        const std::vector<double> z = zScores(image, exact, m);
        std::vector<double> occupied;
        for (size_t i = 0; i < z.size(); ++i)
            if (exact[i] * double(m) >= 10) occupied.push_back(z[i]);
        ASSERT_GT(occupied.size(), 200u);
        double chi2 = 0;
        for (double v : occupied) chi2 += v * v;
        EXPECT_NEAR(chi2 / double(occupied.size()), 1.0, 0.4);
        // |z| > 4 has probability 6e-5 per pixel: allow one.
        EXPECT_GE(fractionWithin(z, 4.0), 1.0 - 1.0 / double(z.size()));
        const double predicted = predictedRmsGray(exact, size, m);
        EXPECT_NEAR(rmsDifferenceGray(image, exact, size) / predicted, 1.0, 0.25);
        // The image's own estimate agrees with the reference's prediction.
        EXPECT_NEAR(estimatedRmsGray(acc) / predicted, 1.0, 0.02);
        EXPECT_LT(std::abs(meanBiasGray(image, exact, size)), 5 * predicted / std::sqrt(480.0));
    }
}

}  // namespace
}  // namespace mcvr
