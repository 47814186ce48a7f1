// Residual clouds where a coarse grid predicts little or sits badly: thin
// vessels (the angiogram's case), pure noise, a factor larger than the
// volume, zoom 8 and a camera inside the volume. The residual image stays
// unbiased with an honest error estimate in each; what changes is how much
// it gains over the plain cloud, which each case prints. `auto` then chooses
// among plain and K = 2, 4, 8 by the samples each needs for one gray level,
// and the choice reaches that error when drawn.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <span>

#include "core/reference/reference_image.h"
#include "core/render/residual_film.h"
#include "core/sampling/residual_choice.h"
#include "core/sampling/residual_preprocess.h"
#include "tests/stability/stability_support.h"
#include "tests/support/residual_checks.h"

namespace mcvr {
namespace {

/// An integer hash of a voxel index, for reproducible grain and noise.
uint32_t voxelHash(int64_t i, int64_t j, int64_t k) {
    uint32_t h = uint32_t(i * 73856093) ^ uint32_t(j * 19349663) ^ uint32_t(k * 83492791);
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    return h ^ (h >> 15);
}

/// Squared distance from p to the segment a-b.
double segmentDistance2(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b) {
    const glm::dvec3 ab = b - a;
    const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
    const glm::dvec3 d = p - (a + t * ab);
    return glm::dot(d, d);
}

/// Four tubes about a voxel wide across a dark 32^3 volume, as the vessels
/// of an angiogram: most of their mass is detail a coarse grid cannot hold.
std::unique_ptr<InMemoryVolume> thinVessels() {
    const glm::dvec3 ends[4][2] = {{{2, 3, 4}, {29, 27, 26}},
                                   {{30, 4, 10}, {3, 28, 20}},
                                   {{16, 1, 2}, {15, 30, 29}},
                                   {{1, 16, 28}, {30, 14, 3}}};
    return test::makeVolume(32, 32, 32, [&](int64_t i, int64_t j, int64_t k) {
        double v = 0.0;
        for (const auto& e : ends)
            v = std::max(v, std::exp(-segmentDistance2(glm::dvec3(i, j, k), e[0], e[1]) / 0.5));
        return v > 0.05 ? float(100.0 * v) : 0.0f;
    });
}

/// Independent uniform values 1..100 in every voxel: the grid predicts only
/// their mean.
std::unique_ptr<InMemoryVolume> pureNoise() {
    return test::makeVolume(24, 24, 24, [](int64_t i, int64_t j, int64_t k) {
        return float(1 + voxelHash(i, j, k) % 100);
    });
}

/// A grainy blob of 6 x 5 x 4 voxels, smaller than the factor 8 along
/// every axis: the grid is one cell, its far knots past the volume.
std::unique_ptr<InMemoryVolume> smallerThanTheFactor() {
    return test::makeVolume(6, 5, 4, [](int64_t i, int64_t j, int64_t k) {
        return float(20 + 10 * std::sin(double(i + 2 * j)) + voxelHash(i, j, k) % 7 + k);
    });
}

/// The stability suite's smooth blob with grain, so both signs have mass.
std::unique_ptr<InMemoryVolume> grainyBlob() {
    auto volume = test::smoothBlob();
    const std::span<const float> grid = volume->samples();
    std::vector<float> samples(grid.begin(), grid.end());
    for (size_t n = 0; n < samples.size(); ++n)
        samples[n] = 100.0f * samples[n] + float(voxelHash(int64_t(n), 1, 2) % 5);
    return std::make_unique<InMemoryVolume>(volume->info(), std::move(samples));
}

ViewParams oblique() {
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = 20;
    return view;
}

ViewParams zoomed(double zoom) {
    ViewParams view = oblique();
    view.zoom = zoom;
    return view;
}

ViewParams insideTheVolume() {
    ViewParams view = oblique();
    view.perspective = true;
    view.distance = 0.3;
    view.fovDeg = 90;
    return view;
}

PreprocessOptions monteCarlo(uint64_t samples) {
    PreprocessOptions o;
    o.samples = samples;
    o.seed = 23;
    o.coding = ChunkCoding::Set;
    o.chunkSamples = 16384;
    return o;
}

/// The residual image of `rc` at `view` after `samples` samples.
ResidualFilm residualImage(const ResidualCloud& rc, const Camera& camera, uint64_t samples) {
    FilmSettings settings;
    settings.size = camera.size();
    ResidualFilm film(rc.cloud.header(), settings,
                      coarseImage(rc.coarse, rc.cloud.header(), camera));
    film.addSamples(rc.cloud, 0, samples, camera);
    return film;
}

struct ResidualCase {
    const char* name;
    std::function<std::unique_ptr<InMemoryVolume>()> volume;
    int factor;
    ViewParams view;
};

class ResidualWhereItFails : public ::testing::TestWithParam<ResidualCase> {};

// Unbiased with an honest estimate at 2^20 samples; the error against the
// plain cloud's at the same count (Eq. 13 from the reference) is reported.
TEST_P(ResidualWhereItFails, StaysUnbiasedAndSaysItsError) {
    const ResidualCase& c = GetParam();
    auto volume = c.volume();
    const ImageSize size{64, 64};
    const Camera camera(volume->info(), c.view, size);
    const auto exact = referenceImage(*volume, KernelType::Tent, camera).intensity;
    const uint64_t m = uint64_t(1) << 20;
    const ResidualCloud rc = preprocessResidual(*volume, monteCarlo(m), c.factor);
    const ResidualFilm film = residualImage(rc, camera, rc.cloud.size());
    test::expectUnbiasedResidualImage(film, exact, size, SamplingMethod::MonteCarlo);
    const double residual = rmsDifferenceGray(film.intensity(), exact, size);
    const double plain = predictedRmsGray(exact, size, m);
    const ResidualFields& r = *rc.cloud.header().residual;
    test::report("residual %-22s K=%d D/F %.3f: %.3f gray at %llu samples, plain %.3f (%.2fx)",
                 c.name, c.factor, r.residualMass() / r.densityMass, residual,
                 (unsigned long long)m, plain, residual / plain);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ResidualWhereItFails,
    ::testing::Values(ResidualCase{"thin vessels", thinVessels, 2, oblique()},
                      ResidualCase{"pure noise", pureNoise, 2, oblique()},
                      ResidualCase{"smaller than K", smallerThanTheFactor, 8, oblique()},
                      ResidualCase{"zoom 8", grainyBlob, 4, zoomed(8.0)},
                      ResidualCase{"camera inside", grainyBlob, 2, insideTheVolume()}),
    [](const auto& param) {
        std::string name = param.param.name;
        std::erase(name, ' ');
        return name;
    });

/// The measured RMS error of `candidate` drawn at its samples for one gray.
double measuredAt(InMemoryVolume& volume, const ResidualCandidate& candidate, const Camera& camera,
                  const std::vector<double>& exact) {
    volume.rewind();
    if (candidate.factor == 0) {
        const PointCloud cloud = preprocess(volume, monteCarlo(candidate.samples));
        return rmsDifferenceGray(test::renderCloud(cloud, camera).intensity(), exact,
                                 camera.size());
    }
    const ResidualCloud rc =
        preprocessResidual(volume, monteCarlo(candidate.samples), candidate.factor);
    return rmsDifferenceGray(residualImage(rc, camera, candidate.samples).intensity(), exact,
                             camera.size());
}

// `auto`'s choice, drawn at the samples it says one gray level at 64^2
// needs, measures about what the plain cloud measures at Eq. 17's count
// (which is about one gray level, not a bound): the residual analogue of the
// count, (D/F)^2 times Eq. 17's, holds where the grid predicts little
// (noise: D/F near 1/2) as where it predicts much (the blob: 0.08), and
// the vessels, whose D exceeds F, keep the plain cloud.
TEST(ResidualAuto, ItsChoiceReachesTheErrorItCountsOn) {
    const ImageSize size{64, 64};
    const std::pair<const char*, std::function<std::unique_ptr<InMemoryVolume>()>> volumes[] = {
        {"thin vessels", thinVessels}, {"pure noise", pureNoise}, {"grainy blob", grainyBlob}};
    for (const auto& [name, make] : volumes) {
        SCOPED_TRACE(name);
        auto volume = make();
        const Camera camera(volume->info(), oblique(), size);
        const auto exact = referenceImage(*volume, KernelType::Tent, camera).intensity;
        const ResidualChoice choice =
            chooseResidualFor(*volume, monteCarlo(1), ImageTarget{size.width, size.height, 1.0});
        for (const ResidualCandidate& c : choice.candidates)
            test::report("auto %-12s %s", name, describeCandidate(c).c_str());
        const double plain = measuredAt(*volume, choice.candidates.front(), camera, exact);
        const double chosen = measuredAt(*volume, choice.best(), camera, exact);
        test::report("auto %-12s chose %s: %.3f gray at %llu samples; plain %.3f at %llu", name,
                     choice.best().factor ? ("K = " + std::to_string(choice.best().factor)).c_str()
                                          : "plain",
                     chosen, (unsigned long long)choice.best().samples, plain,
                     (unsigned long long)choice.candidates.front().samples);
        EXPECT_LT(plain, 1.25);
        EXPECT_LT(chosen, 1.2 * plain);
    }
}

}  // namespace
}  // namespace mcvr
