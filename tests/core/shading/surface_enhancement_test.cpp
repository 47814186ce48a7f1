// Surface-enhanced clouds: their sample density follows the reconstruction
// of the gradient magnitude (chi-square against exact cell probabilities,
// pooled cells, Sidak-corrected), for MC, QMC and hybrid; the test can tell
// them from density clouds; the header marks them and keeps them apart.

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/sampling/preprocess.h"
#include "core/shading/normal_pass.h"
#include "core/shading/surface_enhancement.h"
#include "core/util/error.h"
#include "core/volume/volume_hash.h"
#include "tests/core/shading/shading_test_util.h"
#include "tests/support/statistics.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

PreprocessOptions options(SamplingMethod method, KernelType kernel, uint64_t samples) {
    PreprocessOptions o;
    o.method = method;
    o.kernel = kernel;
    o.samples = samples;
    o.positions = PositionEncoding::Float32;
    o.chunkSamples = 4096;
    return o;
}

/// With the box kernel a sample stays in its voxel: the counts per voxel
/// against the weights `weights` (|g| or f per voxel).
test::ChiSquareResult voxelTest(const PointCloud& cloud, const InMemoryVolume& weights) {
    const auto& d = weights.info().dims;
    double total = 0.0;
    for (float w : weights.samples()) total += w;
    std::vector<double> observed(weights.samples().size(), 0.0), expected(observed.size());
    for (uint64_t k = 0; k < cloud.size(); ++k) {
        const glm::dvec3 u = test::positionOf(cloud, k);
        int64_t c[3];
        for (int a = 0; a < 3; ++a)
            c[a] = std::clamp<int64_t>(int64_t(std::floor(u[a] + 0.5)), 0, d[size_t(a)] - 1);
        observed[size_t((c[2] * d[1] + c[1]) * d[0] + c[0])] += 1.0;
    }
    for (size_t v = 0; v < expected.size(); ++v)
        expected[v] = weights.samples()[v] / total * double(cloud.size());
    return test::chiSquare(observed, expected);
}

TEST(SurfaceEnhancement, VoxelCountsFollowTheGradientMagnitude) {
    auto density = test::makeLumpyVolume(6, 5, 7);
    const InMemoryVolume magnitude = test::gradientMagnitudes(*density);
    const double alpha = test::sidak(0.01, 4);
    for (SamplingMethod m :
         {SamplingMethod::MonteCarlo, SamplingMethod::Hybrid, SamplingMethod::QuasiMonteCarlo}) {
        const PointCloud cloud =
            preprocessSurfaceEnhanced(*density, options(m, KernelType::Box, 300000));
        const auto r = voxelTest(cloud, magnitude);
        EXPECT_GT(r.pValue, alpha) << methodName(m) << ": " << r.describe();
        if (m == SamplingMethod::MonteCarlo) {
            // The test has power: the same counts are far from the density.
            const auto wrong = voxelTest(cloud, *density);
            EXPECT_LT(wrong.pValue, 1e-9) << wrong.describe();
        }
    }
}

TEST(SurfaceEnhancement, TentCloudsFollowTheReconstructedMagnitudeAlongZ) {
    // The z-marginal in half-voxel cells: P(cell) = sum_k G_k (H(z1 - k) - H(z0 - k)) / sum G,
    // with G_k the slice sums of |g| and H the tent's CDF.
    auto density = test::makeLumpyVolume(5, 6, 9, 3);
    const InMemoryVolume magnitude = test::gradientMagnitudes(*density);
    const auto& d = magnitude.info().dims;
    std::vector<double> sliceSum(size_t(d[2]), 0.0);
    double total = 0.0;
    for (int64_t k = 0; k < d[2]; ++k)
        for (int64_t v = 0; v < d[0] * d[1]; ++v) {
            sliceSum[size_t(k)] += magnitude.samples()[size_t(k * d[0] * d[1] + v)];
            total += magnitude.samples()[size_t(k * d[0] * d[1] + v)];
        }
    const PointCloud cloud = preprocessSurfaceEnhanced(
        *density, options(SamplingMethod::MonteCarlo, KernelType::Tent, 200000));
    const int cells = int(2 * (d[2] + 1));
    std::vector<double> observed(size_t(cells), 0.0), expected(size_t(cells), 0.0);
    for (uint64_t k = 0; k < cloud.size(); ++k) {
        const double z = test::positionOf(cloud, k).z;
        observed[size_t(std::clamp(int(std::floor((z + 1.0) * 2.0)), 0, cells - 1))] += 1.0;
    }
    for (int c = 0; c < cells; ++c) {
        const double z0 = -1.0 + 0.5 * c, z1 = z0 + 0.5;
        for (int64_t k = 0; k < d[2]; ++k)
            expected[size_t(c)] += sliceSum[size_t(k)] / total *
                                   (kernelCdf(KernelType::Tent, z1 - double(k)) -
                                    kernelCdf(KernelType::Tent, z0 - double(k)));
        expected[size_t(c)] *= double(cloud.size());
    }
    const auto r = test::chiSquare(observed, expected);
    EXPECT_GT(r.pValue, 0.01) << r.describe();
}

TEST(SurfaceEnhancement, HeaderMarksTheCloudAndKeepsItApart) {
    auto density = test::makeLumpyVolume(6, 5, 7);
    const auto o = options(SamplingMethod::MonteCarlo, KernelType::Tent, 5000);
    PointCloud enhanced = preprocessSurfaceEnhanced(*density, o);
    const PointCloud plain = preprocess(*density, o);
    EXPECT_TRUE(isSurfaceEnhanced(enhanced.header()));
    EXPECT_FALSE(isSurfaceEnhanced(plain.header()));
    EXPECT_EQ(densityVolumeHash(enhanced.header()), hashVolume(*density));
    EXPECT_EQ(densityVolumeHash(plain.header()), plain.header().volumeHash);
    EXPECT_NE(enhanced.header().volumeHash, plain.header().volumeHash);
    EXPECT_NE(enhanced.header().contentHash(), plain.header().contentHash());
    // Normals of an enhanced cloud come from the density, checked by its hash.
    addNormals(enhanced, *density);
    std::stringstream file;
    writeCloud(file, enhanced);
    const PointCloud back = readCloud(file);
    EXPECT_TRUE(isSurfaceEnhanced(back.header()));
    EXPECT_EQ(densityVolumeHash(back.header()), hashVolume(*density));
    EXPECT_EQ(back.header().contentHash(), enhanced.header().contentHash());
}

TEST(SurfaceEnhancement, MalformedMarkIsACloudError) {
    CloudHeader h;
    h.extra[kSurfaceEnhancedField] = "{\"field\": \"gradientMagnitude\"}";
    EXPECT_THROW(densityVolumeHash(h), CloudError);
}

}  // namespace
}  // namespace mcvr
