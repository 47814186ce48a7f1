// The core promise of the method, end to end: an X-ray image rendered from
// a cloud is an unbiased estimate of the exact pixel integrals, its RMS
// error is the one Monte Carlo theory predicts, sqrt(mean p (1 - p) / M),
// and quasi-Monte Carlo does better at the same M. Compared against the
// closed-form axis-view reference (CONVENTIONS.md).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/image/image_metrics.h"
#include "core/reference/axis_projection.h"
#include "core/render/accumulator.h"
#include "core/sampling/preprocess.h"
#include "core/volume_io/open_volume.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

struct Measured {
    double rms = 0.0, predicted = 0.0, passFraction = 0.0;
};

Measured renderAndCompare(InMemoryVolume& volume, SamplingMethod method, KernelType kernel,
                          uint64_t samples, ViewParams view, ImageSize size) {
    PreprocessOptions o;
    o.method = method;
    o.kernel = kernel;
    o.samples = samples;
    const PointCloud cloud = preprocess(volume, o);
    const Camera camera(volume.info(), view, size);
    Accumulator acc(size);
    acc.add(cloud.header(), cloud.positions(), camera);
    const std::vector<double> exact = exactAxisImage(volume, kernel, camera);
    const std::vector<float> image = acc.intensity();
    Measured m;
    m.rms = rmsDifferenceGray(image, exact, size);
    m.predicted = predictedRmsGray(exact, size, cloud.size());
    m.passFraction = fractionWithin(zScores(image, exact, cloud.size()), 3.0);
    return m;
}

// Sixteen-ish voxels per axis, anisotropic, with empty voxels and slices.
std::unique_ptr<InMemoryVolume> testVolume() {
    return test::makeLumpyVolume(24, 20, 16, 17, glm::dvec3(1.0, 1.5, 2.5));
}

TEST(XrayAccuracy, MonteCarloErrorMatchesItsPrediction) {
    auto volume = testVolume();
    const ImageSize size{48, 40};
    for (KernelType k : {KernelType::Tent, KernelType::Box, KernelType::BSpline}) {
        for (uint64_t M : {uint64_t(100000), uint64_t(1000000), uint64_t(10000000)}) {
            if (k != KernelType::Tent && M > 1000000) continue;  // one long run is enough
            const Measured m =
                renderAndCompare(*volume, SamplingMethod::MonteCarlo, k, M, {}, size);
            const double ratio = m.rms / m.predicted;
            EXPECT_NEAR(ratio, 1.0, 0.1)
                << kernelName(k) << " M=" << M << " rms " << m.rms << " predicted " << m.predicted;
            EXPECT_GT(m.passFraction, 0.99) << kernelName(k) << " M=" << M;
        }
    }
}

TEST(XrayAccuracy, EveryAxisViewIsUnbiased) {
    auto volume = testVolume();
    const ImageSize size{40, 32};
    for (auto [az, el] :
         {std::pair{90.0, 0.0}, {180.0, 0.0}, {270.0, 0.0}, {0.0, 90.0}, {0.0, -90.0}}) {
        ViewParams view;
        view.azimuthDeg = az;
        view.elevationDeg = el;
        const Measured m = renderAndCompare(*volume, SamplingMethod::MonteCarlo, KernelType::Tent,
                                            1000000, view, size);
        EXPECT_NEAR(m.rms / m.predicted, 1.0, 0.1) << "azimuth " << az << " elevation " << el;
    }
}

TEST(XrayAccuracy, QuasiMonteCarloBeatsMonteCarloAtTheSameCount) {
    auto volume = testVolume();
    const ImageSize size{48, 40};
    for (uint64_t M : {uint64_t(1) << 17, uint64_t(1) << 20, uint64_t(1) << 23}) {
        const Measured mc = renderAndCompare(*volume, SamplingMethod::MonteCarlo, KernelType::Tent,
                                             M - 1, {}, size);
        const Measured qmc = renderAndCompare(*volume, SamplingMethod::QuasiMonteCarlo,
                                              KernelType::Tent, M, {}, size);
        const Measured hybrid =
            renderAndCompare(*volume, SamplingMethod::Hybrid, KernelType::Tent, M, {}, size);
        EXPECT_LT(qmc.rms, 0.8 * mc.rms) << "M=" << M << " qmc " << qmc.rms << " mc " << mc.rms;
        EXPECT_LT(hybrid.rms, 1.05 * mc.rms) << "M=" << M;
    }
}

TEST(XrayAccuracy, RealCtVolume) {
    const std::filesystem::path file = std::filesystem::path(MCVR_SHARED_DATA) / "headsq.nhdr";
    if (!std::filesystem::exists(file)) GTEST_SKIP() << "no shared data at " << file;
    auto source = openVolume(file);
    auto volume = readAll(*source);
    const Measured m = renderAndCompare(*volume, SamplingMethod::MonteCarlo, KernelType::Tent,
                                        4000000, {}, ImageSize{128, 128});
    EXPECT_NEAR(m.rms / m.predicted, 1.0, 0.1) << "rms " << m.rms << " predicted " << m.predicted;
}

}  // namespace
}  // namespace mcvr
