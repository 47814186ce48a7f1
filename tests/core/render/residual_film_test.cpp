// Residual clouds from preprocess to image: the coarse part h is the fine
// reconstruction of g, the coarse image plus the residual parts' exact
// images is the exact image, the estimate is unbiased (block z-scores) with
// an error estimate that matches the measured error, and the degenerate
// volumes (constant, empty) and the kernels and modes it refuses.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "core/cloud/chunk_schedule.h"
#include "core/image/image_metrics.h"
#include "core/reference/reconstructed_density.h"
#include "core/reference/reference_image.h"
#include "core/render/residual_film.h"
#include "core/sampling/residual_preprocess.h"
#include "core/sampling/residual_source.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
#include "tests/support/residual_checks.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

// A smooth blob with grain on it, so that both residual signs have mass.
std::unique_ptr<InMemoryVolume> makeGrainyBlob() {
    return test::makeVolume(24, 20, 18, [](int64_t i, int64_t j, int64_t k) {
        const double x = (i - 11.5) / 9, y = (j - 9.5) / 8, z = (k - 8.5) / 7;
        const double r2 = x * x + y * y + z * z;
        const uint32_t h = uint32_t(i * 73856093) ^ uint32_t(j * 19349663) ^ uint32_t(k * 83492791);
        return r2 < 1.0 ? float(100 * (1 - r2) + (h % 17)) : 0.0f;
    });
}

Camera obliqueCamera(const VolumeInfo& info, ImageSize size, bool perspective = false) {
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = 20;
    view.perspective = perspective;
    return Camera(info, view, size);
}

PreprocessOptions optionsFor(SamplingMethod method, uint64_t samples, uint64_t seed = 11) {
    PreprocessOptions o;
    o.method = method;
    o.samples = samples;
    o.seed = seed;
    o.coding = ChunkCoding::Set;
    o.chunkSamples = 16384;
    return o;
}

TEST(ResidualCloud, CoarsePartIsTheTrilinearPredictionInsideTheGrid) {
    const auto volume = makeGrainyBlob();
    for (int k : {2, 4, 8}) {
        const CoarseGrid grid = fitCoarseGrid(*volume, k, CoarseFit::TentMean);
        const ReconstructedDensity h(predictedVolume(grid, volume->info()), KernelType::Tent);
        std::mt19937_64 rng(k);
        std::uniform_real_distribution<double> ux(0, 23), uy(0, 19), uz(0, 17);
        for (int n = 0; n < 200; ++n) {
            const glm::dvec3 u(ux(rng), uy(rng), uz(rng));
            // g, trilinear over the coarse cell, from the knots directly.
            double g = 0.0;
            for (int c = 0; c < 8; ++c) {
                double w = 1.0;
                int64_t q[3];
                for (int a = 0; a < 3; ++a) {
                    const double t = u[a] / k;
                    const int64_t lo = std::min<int64_t>(int64_t(t), grid.dims[size_t(a)] - 1);
                    const int bit = (c >> a) & 1;
                    w *= bit ? t - double(lo) : 1.0 - (t - double(lo));
                    q[a] = std::min<int64_t>(lo + bit, grid.dims[size_t(a)] - 1);
                }
                g += w * grid.at(q[0], q[1], q[2]);
            }
            ASSERT_NEAR(h.density(u + h.cellShift()), g, 1e-3 * (1 + std::abs(g))) << "K=" << k;
        }
    }
}

TEST(ResidualCloud, CoarseImagePlusExactResidualsIsTheExactImage) {
    const auto volume = makeGrainyBlob();
    const ImageSize size{48, 48};
    for (bool perspective : {false, true}) {
        const Camera camera = obliqueCamera(volume->info(), size, perspective);
        const ResidualCloud rc =
            preprocessResidual(*volume, optionsFor(SamplingMethod::MonteCarlo, 1000), 2);
        const ResidualFields& r = *rc.cloud.header().residual;
        const std::vector<double> coarse = coarseImage(rc.coarse, rc.cloud.header(), camera);
        ResidualSource plus(*volume, rc.coarse, 1), minus(*volume, rc.coarse, -1);
        const auto p = referenceImage(*readAll(plus), KernelType::Tent, camera).intensity;
        const auto m = referenceImage(*readAll(minus), KernelType::Tent, camera).intensity;
        const auto f = referenceImage(*volume, KernelType::Tent, camera).intensity;
        std::vector<float> sum(f.size());
        for (size_t i = 0; i < f.size(); ++i)
            sum[i] = float(coarse[i] + r.positiveMass / r.densityMass * p[i] -
                           r.negativeMass / r.densityMass * m[i]);
        EXPECT_LT(rmsDifferenceGray(sum, f, size), 0.01) << "perspective " << perspective;
    }
}

void expectUnbiased(InMemoryVolume& volume, SamplingMethod method, uint64_t samples, int k,
                    ImageSize size) {
    const Camera camera = obliqueCamera(volume.info(), size);
    const auto exact = referenceImage(volume, KernelType::Tent, camera).intensity;
    const ResidualCloud rc = preprocessResidual(volume, optionsFor(method, samples), k);
    FilmSettings settings;
    settings.size = size;
    ResidualFilm film(rc.cloud.header(), settings,
                      coarseImage(rc.coarse, rc.cloud.header(), camera));
    film.addSamples(rc.cloud, 0, rc.cloud.size(), camera);
    test::expectUnbiasedResidualImage(film, exact, size, method);
}

TEST(ResidualCloud, UnbiasedOnASyntheticVolume) {
    const auto volume = makeGrainyBlob();
    for (SamplingMethod method : {SamplingMethod::MonteCarlo, SamplingMethod::QuasiMonteCarlo})
        expectUnbiased(*volume, method, 2'000'000, 2, {64, 64});
}

TEST(ResidualCloud, UnbiasedOnTheEngine) {
    auto source = openVolume(std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr");
    const auto volume = readAll(*source);
    for (SamplingMethod method : {SamplingMethod::MonteCarlo, SamplingMethod::QuasiMonteCarlo})
        expectUnbiased(*volume, method, 1'000'000, 4, {64, 64});
}

// Every real volume of the shared data folder, at three sample counts: the
// prefixes (whole chunks) of one Monte Carlo residual cloud at K = 2. The
// counts stop at 1M: on the aneurism, the volume with the largest residual,
// the error then stays near a gray level, where the reference integrator's
// own error (about a quarter of a gray level on its thin vessels at 128^2)
// moves the measured RMS by a few percent; at 4M it would move it by 15 %.
class ResidualOnSharedVolume : public ::testing::TestWithParam<const char*> {};

TEST_P(ResidualOnSharedVolume, UnbiasedAtThreeCounts) {
    const auto file = std::filesystem::path(MCVR_SHARED_DATA) / GetParam();
    if (!std::filesystem::exists(file)) GTEST_SKIP() << "no shared data at " << file;
    const auto volume = readAll(*openVolume(file));
    const ImageSize size{128, 128};
    const Camera camera = obliqueCamera(volume->info(), size);
    const auto exact = referenceImage(*volume, KernelType::Tent, camera).intensity;
    const ResidualCloud rc =
        preprocessResidual(*volume, optionsFor(SamplingMethod::MonteCarlo, 1 << 20), 2);
    const CloudHeader& h = rc.cloud.header();
    const std::vector<double> coarse = coarseImage(rc.coarse, h, camera);
    for (const uint64_t want : {uint64_t(1) << 16, uint64_t(1) << 18, h.sampleCount}) {
        const uint64_t n =
            want < h.sampleCount ? firstSampleOfChunk(h, chunkOfSample(h, want)) : want;
        SCOPED_TRACE(std::to_string(n) + " samples");
        FilmSettings settings;
        settings.size = size;
        ResidualFilm film(h, settings, coarse);
        film.addSamples(rc.cloud, 0, n, camera);
        test::expectUnbiasedResidualImage(film, exact, size, SamplingMethod::MonteCarlo);
    }
}

INSTANTIATE_TEST_SUITE_P(Shared, ResidualOnSharedVolume,
                         ::testing::Values("engine.nhdr", "lobster_zfp.nhdr", "foot.nhdr",
                                           "aneurism.nhdr", "cthead.nhdr", "headsq.nhdr",
                                           "frog.nhdr"),
                         [](const auto& param) {
                             std::string name = param.param;
                             return name.substr(0, name.find_first_of("._"));
                         });

TEST(ResidualCloud, PrefixesKeepBothSignsAndTheirCounts) {
    const auto volume = makeGrainyBlob();
    PreprocessOptions o = optionsFor(SamplingMethod::MonteCarlo, 100000);
    o.chunkSchedule = {1024, 4096};
    const ResidualCloud rc = preprocessResidual(*volume, o, 4);
    const CloudHeader& h = rc.cloud.header();
    const std::vector<int> signs = residualChunkSigns(h);
    ASSERT_EQ(signs.size(), chunkCount(h));
    EXPECT_EQ(signs[0], 1);
    EXPECT_EQ(signs[1], -1);
    const SignedCounts all = residualPrefixCounts(h, h.sampleCount);
    EXPECT_EQ(all.positive + all.negative, h.sampleCount);
    const double share = h.residual->positiveMass / h.residual->residualMass();
    EXPECT_NEAR(double(all.positive) / double(h.sampleCount), share, 16384.0 / 100000);
    const SignedCounts two = residualPrefixCounts(h, 1024 + 100);
    EXPECT_EQ(two.positive, 1024u);
    EXPECT_EQ(two.negative, 100u);
}

TEST(ResidualCloud, IdentityAndHeaderCarryTheFactor) {
    const auto volume = makeGrainyBlob();
    const auto o = optionsFor(SamplingMethod::MonteCarlo, 5000);
    const CloudHeader two = preprocessResidual(*volume, o, 2).cloud.header();
    const CloudHeader four = preprocessResidual(*volume, o, 4).cloud.header();
    EXPECT_EQ(two.formatVersion, 3);
    EXPECT_EQ(two.residual->factor, 2);
    EXPECT_NE(two.contentHash(), four.contentHash());
    EXPECT_NE(two.contentHash(), preprocess(*volume, o).header().contentHash());
}

TEST(ResidualCloud, AConstantVolumeIsItsCoarseImage) {
    const auto volume = test::makeVolume(12, 10, 9, [](int64_t, int64_t, int64_t) { return 5.0f; });
    const ResidualCloud rc =
        preprocessResidual(*volume, optionsFor(SamplingMethod::MonteCarlo, 5000), 2);
    EXPECT_EQ(rc.cloud.size(), 0u);
    const ImageSize size{32, 32};
    const Camera camera = obliqueCamera(volume->info(), size);
    FilmSettings settings;
    settings.size = size;
    ResidualFilm film(rc.cloud.header(), settings,
                      coarseImage(rc.coarse, rc.cloud.header(), camera));
    film.addSamples(rc.cloud, 0, rc.cloud.size(), camera);
    EXPECT_EQ(film.estimatedRmsGray(), 0.0);
    const auto exact = referenceImage(*volume, KernelType::Tent, camera).intensity;
    EXPECT_LT(rmsDifferenceGray(film.intensity(), exact, size), 0.01);
}

TEST(ResidualCloud, RefusesWhatItCannotDrawOrShow) {
    const auto empty = test::makeVolume(6, 6, 6, [](int64_t, int64_t, int64_t) { return 0.0f; });
    EXPECT_THROW(preprocessResidual(*empty, optionsFor(SamplingMethod::MonteCarlo, 100), 2),
                 VolumeError);
    const auto volume = makeGrainyBlob();
    PreprocessOptions box = optionsFor(SamplingMethod::MonteCarlo, 100);
    box.kernel = KernelType::Box;
    EXPECT_THROW(preprocessResidual(*volume, box, 2), ArgumentError);
    EXPECT_THROW(preprocessResidual(*volume, optionsFor(SamplingMethod::MonteCarlo, 100), 3),
                 ArgumentError);
    const ResidualCloud rc =
        preprocessResidual(*volume, optionsFor(SamplingMethod::MonteCarlo, 100), 2);
    FilmSettings shaded;
    shaded.size = {8, 8};
    shaded.mode = RenderMode::Shaded;
    EXPECT_THROW(ResidualFilm(rc.cloud.header(), shaded, std::vector<double>(64)), ArgumentError);
}

}  // namespace
}  // namespace mcvr
