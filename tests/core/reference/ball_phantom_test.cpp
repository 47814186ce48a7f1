// The ball phantom's closed form against the project's numerical reference
// of its sampled volume: the two must converge to each other as the voxels
// shrink (the sampled volume's error is O(h^2)), which also checks that the
// phantom's world and its image follow the camera of CONVENTIONS.md.

#include "core/reference/ball_phantom.h"

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/reference/numerical_image.h"
#include "core/util/error.h"
#include "tests/core/reference/reference_test_views.h"

namespace mcvr {
namespace {

VolumeInfo cube(int64_t n) {
    VolumeInfo info;
    info.dims = {n, n, n};
    info.type = ScalarType::Float32;
    info.name = "phantom";
    return info;
}

std::unique_ptr<InMemoryVolume> sampled(const BallPhantom& phantom, const VolumeInfo& info) {
    std::vector<float> samples(size_t(info.voxelCount()));
    for (int64_t z = 0; z < info.dims[2]; ++z)
        phantom.sampleSlice(info, z,
                            std::span<float>(samples).subspan(size_t(z * info.sliceVoxels()),
                                                              size_t(info.sliceVoxels())));
    return std::make_unique<InMemoryVolume>(info, std::move(samples));
}

/// An off-centre ball with a hole and a lump, for a box 64 mm wide.
BallPhantom lumpyBall() {
    return BallPhantom({{glm::dvec3(2, -3, 1), 26.0, 100.0},
                        {glm::dvec3(8, 6, -4), 7.0, -40.0},
                        {glm::dvec3(-12, 4, 10), 9.0, 70.0}});
}

TEST(BallPhantom, SlicesHoldTheDensityAtTheVoxelCentres) {
    const BallPhantom phantom = BallPhantom::textured(40, 7, 1000.0);
    const VolumeInfo info = cube(40);
    std::vector<float> slice(size_t(info.sliceVoxels()));
    for (int64_t z : {0, 7, 19, 20, 33, 39}) {
        phantom.sampleSlice(info, z, slice);
        for (int64_t y = 0; y < 40; y += 3)
            for (int64_t x = 0; x < 40; x += 2) {
                const double want = phantom.density(info.indexToWorld(glm::dvec3(x, y, z)));
                ASSERT_NEAR(slice[size_t(y * 40 + x)], want, 1e-4 * 1000.0)
                    << "voxel " << x << "," << y << "," << z;
            }
    }
}

TEST(BallPhantom, TexturedStaysWithinItsMaximumAndIsNonNegative) {
    const BallPhantom phantom = BallPhantom::textured(64, 20030101, 65535.0);
    EXPECT_EQ(phantom.balls().size(), 33u);
    const auto volume = sampled(phantom, cube(64));
    const auto [lo, hi] = std::minmax_element(volume->samples().begin(), volume->samples().end());
    EXPECT_GE(*lo, 0.0f);
    EXPECT_LE(*hi, 65535.0f);
    EXPECT_GT(*hi, 0.5 * 65535.0);
}

TEST(BallPhantom, MassIsTheSampledVolumesSum) {
    const BallPhantom phantom = lumpyBall();
    VolumeInfo info = cube(96);
    info.spacing = glm::dvec3(64.0 / 96.0);
    const auto volume = sampled(phantom, info);
    const double sum = std::accumulate(volume->samples().begin(), volume->samples().end(), 0.0);
    EXPECT_NEAR(sum * std::pow(64.0 / 96.0, 3) / phantom.mass(), 1.0, 1e-3);
}

TEST(BallPhantom, ImageHoldsAllTheMassWhenTheVolumeIsInTheFrame) {
    const BallPhantom phantom = BallPhantom::textured(64, 3, 1000.0);
    const Camera camera = test::orbitCamera(cube(64), 30, 20, {96, 80});
    const std::vector<double> image = phantom.image(camera);
    EXPECT_NEAR(std::accumulate(image.begin(), image.end(), 0.0), 1.0, 1e-6);
    EXPECT_GE(*std::min_element(image.begin(), image.end()), 0.0);
}

// Measured (gray levels RMS at 64^2, az 30 el 20): 0.51 at 24^3, 0.13 at 48^3.
TEST(BallPhantom, SampledVolumesConvergeToTheClosedFormAtSecondOrder) {
    const ImageSize size{64, 64};
    double previous = 0;
    for (int64_t n : {24, 48}) {
        const BallPhantom phantom = lumpyBall();
        VolumeInfo info = cube(n);
        info.spacing = glm::dvec3(64.0 / double(n));
        const Camera camera = test::orbitCamera(info, 30, 20, size);
        const auto volume = sampled(phantom, info);
        const double error = test::rmsGray(numericalImage(*volume, KernelType::Tent, camera),
                                           phantom.image(camera), size);
        SCOPED_TRACE(testing::Message() << n << "^3: " << error << " gray");
        if (previous > 0) {
            EXPECT_LT(error, previous / 3.0);
        }
        previous = error;
    }
    EXPECT_LT(previous, 0.5);
}

TEST(BallPhantom, AMirroredViewIsNotTheSameImage) {
    const BallPhantom phantom = lumpyBall();
    const VolumeInfo info = cube(64);
    const ImageSize size{48, 48};
    const std::vector<double> a = phantom.image(test::orbitCamera(info, 30, 20, size));
    const std::vector<double> b = phantom.image(test::orbitCamera(info, 210, -20, size));
    EXPECT_GT(test::rmsGray(a, b, size), 1.0);
}

TEST(BallPhantom, RefusesHolesThatCouldMakeTheDensityNegative) {
    EXPECT_THROW(BallPhantom({{glm::dvec3(0), 10, 1.0}, {glm::dvec3(0), 2, -2.0}}), ArgumentError);
    EXPECT_THROW(BallPhantom({{glm::dvec3(0), 10, 1.0}, {glm::dvec3(9, 0, 0), 2, -0.1}}),
                 ArgumentError);
    EXPECT_THROW(BallPhantom({{glm::dvec3(0), 10, 5.0},
                              {glm::dvec3(1, 0, 0), 2, -0.1},
                              {glm::dvec3(-1, 0, 0), 2, -0.1}}),
                 ArgumentError);
    EXPECT_THROW(BallPhantom({{glm::dvec3(0), 0, 1.0}}), ArgumentError);
    EXPECT_NO_THROW(BallPhantom({{glm::dvec3(0), 10, 1.0}, {glm::dvec3(1, 0, 0), 2, -0.5}}));
}

TEST(BallPhantom, JsonRoundTripsAndNamesWhatIsMissing) {
    const BallPhantom phantom = BallPhantom::textured(32, 11, 100.0);
    const BallPhantom back = BallPhantom::fromJson(nlohmann::json::parse(phantom.toJson().dump()));
    ASSERT_EQ(back.balls().size(), phantom.balls().size());
    EXPECT_EQ(back.mass(), phantom.mass());
    try {
        BallPhantom::fromJson(nlohmann::json::parse(R"({"balls":[{"centre":[0,0],"radius":1}]})"));
        FAIL() << "a ball without a peak was accepted";
    } catch (const ArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("ball 0"), std::string::npos) << e.what();
    }
}

TEST(BallPhantom, RefusesPerspectiveViews) {
    ViewParams view;
    view.perspective = true;
    view.fovDeg = 40;
    const Camera camera(cube(16), view, {8, 8});
    EXPECT_THROW(BallPhantom::textured(16, 1, 1.0).image(camera), ArgumentError);
}

}  // namespace
}  // namespace mcvr
