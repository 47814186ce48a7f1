// Model no more than a scene needs: the renderer says how many samples and
// how many bits per position the requested image can use, and preprocess
// --for-size stores no more samples than the largest image it is meant for.

#include <cmath>
#include <regex>

#include <gtest/gtest.h>

#include "core/cloud/cloud_reader.h"
#include "core/render/image_quantization.h"
#include "core/render/view_budget.h"
#include "core/util/error.h"
#include "server/offline/commands.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/stability/stability_support.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

// The bits are the fewest whose step over the volume's largest extent is
// within a quarter of the pixel: one bit fewer would not be.
void expectFewestBits(const VolumeInfo& info, const Camera& camera, double pixel) {
    const int bits = positionBitsForView(info, camera);
    const glm::dvec3 e = info.extent();
    const double extent = std::max({e.x, e.y, e.z});
    EXPECT_LE(std::ldexp(extent, -bits), pixel / 4.0);
    EXPECT_GT(std::ldexp(extent, -(bits - 1)), pixel / 4.0);
}

TEST(SceneBudget, PositionBitsResolveAQuarterPixel) {
    VolumeInfo engine;
    engine.dims = {256, 256, 128};
    for (auto [size, zoom] : {std::pair{ImageSize{256, 256}, 1.0},
                              {ImageSize{512, 512}, 1.0},
                              {ImageSize{512, 512}, 8.0},
                              {ImageSize{64, 48}, 1.5}}) {
        const Camera camera = test::axisCamera(engine, size, 30, 20, zoom);
        expectFewestBits(engine, camera, camera.pixelSize());
        test::report("positions: engine at %s, zoom %g: %d bits per axis", toString(size).c_str(),
                     zoom, positionBitsForView(engine, camera));
    }
    // 512^2 at zoom 1: pixels of 443 / 512 voxels, a quarter is 0.22, over
    // 256 voxels: 1183 steps, 11 bits; zoom 8 adds 3.
    EXPECT_EQ(positionBitsForView(engine, test::axisCamera(engine, {512, 512})), 11);
    EXPECT_EQ(positionBitsForView(engine, test::axisCamera(engine, {512, 512}, 0, 0, 8)), 14);

    ViewParams view;
    view.perspective = true;
    view.distance = 2.0;
    const Camera outside(engine, view, {256, 256});
    const double nearest = (view.distance - 1.0) * outside.baseRadius();
    expectFewestBits(engine, outside, 2.0 * nearest * outside.tanHalfFov() / 256);
    view.distance = 0.5;
    EXPECT_EQ(positionBitsForView(engine, Camera(engine, view, {256, 256})), 32);
}

TEST(SceneBudget, TheViewBudgetIsEq17ForTheSamplesInTheImage) {
    const ImageSize size{256, 256};
    EXPECT_EQ(samplesForOneGrayLevelInView(size, 1.0), samplesForOneGrayLevel(size));
    // phi (W H - phi) B^2 L^2 with B L = 16.
    EXPECT_EQ(samplesForOneGrayLevelInView(size, 0.25),
              uint64_t(std::ceil(0.25 * (65536 - 0.25) * 256)));
    EXPECT_EQ(samplesForZoomedImage(size, 2.0), samplesForOneGrayLevel({512, 512}));
    EXPECT_THROW(samplesForOneGrayLevelInView(size, 0.0), ArgumentError);
    EXPECT_THROW(samplesForOneGrayLevelInView(size, 1.5), ArgumentError);
    EXPECT_THROW(samplesForZoomedImage(size, 0.5), ArgumentError);
}

class PreprocessForSize : public testing::Test {
  protected:
    void SetUp() override {
        volume = (dir / "lumpy.nrrd").string();
        test::writeNrrd(volume, *test::makeLumpyVolume(12, 10, 8, 3));
    }
    uint64_t samplesStored(std::vector<std::string> extra, std::string* out) {
        const std::string cloud = (dir / "c.mcpc").string();
        std::vector<std::string> words = {"preprocess", volume, "-o", cloud};
        words.insert(words.end(), extra.begin(), extra.end());
        const test::CommandOutput r = test::runCommand(runPreprocess, words);
        EXPECT_EQ(r.status, 0);
        *out = r.out;
        return CloudReader(std::filesystem::path(cloud)).header().sampleCount;
    }
    test::TempDir dir;
    std::string volume;
};

TEST_F(PreprocessForSize, StoresTheEq17CountOfItsLargestImage) {
    std::string out;
    const uint64_t small = samplesStored({"--for-size", "64x64"}, &out);
    const size_t why = out.find("chose");
    test::report("preprocess --for-size 64x64: %llu samples stored; it says: %s",
                 (unsigned long long)small, out.substr(why, out.find('\n', why) - why).c_str());
    EXPECT_EQ(small, samplesForOneGrayLevel({64, 64}));  // 4095 * 256, not the default 16M
    EXPECT_NE(out.find("chose 1048320 samples: Eq. 17 for 64x64 at zoom 1"), std::string::npos)
        << out;

    // The cloud's cells resolve the image it was made for.
    const test::CommandOutput r = test::runCommand(
        runRender, {"render", (dir / "c.mcpc").string(), "-o", (dir / "c.png").string(), "--size",
                    "64x64", "--azimuth", "30", "--elevation", "20"});
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        r.out, m,
        std::regex(R"((\d+) bits per axis resolve a quarter pixel \(the cloud stores cells of )"
                   R"(1/(\d+) voxel, (\d+) bits\))")))
        << r.out;
    test::report(
        "preprocess --for-size 64x64: rendering it at 64x64 needs %s bits, the cloud's "
        "cells of 1/%s voxel hold %s",
        m[1].str().c_str(), m[2].str().c_str(), m[3].str().c_str());
    EXPECT_GE(std::stoi(m[3].str()), std::stoi(m[1].str()));
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;

    const uint64_t zoomed = samplesStored({"--for-size", "64x64", "--max-zoom", "2"}, &out);
    EXPECT_EQ(zoomed, samplesForOneGrayLevel({128, 128}));
    EXPECT_EQ(zoomed, samplesForZoomedImage({64, 64}, 2.0));

    // Given explicitly, --samples wins.
    EXPECT_EQ(samplesStored({"--for-size", "64x64", "--samples", "64K"}, &out), 65536u);
    EXPECT_EQ(out.find("Eq. 17 for"), std::string::npos) << out;
}

TEST(RenderBudget, PrintsTheBitsAndTheViewsBudget) {
    test::TempDir dir;
    auto volume = test::makeLumpyVolume(12, 10, 8, 3);
    const std::string path = (dir / "lumpy.nrrd").string();
    test::writeNrrd(path, *volume);
    const test::CommandOutput r =
        test::runCommand(runRender, {"render", path, "-o", (dir / "l.png").string(), "--size",
                                     "64x64", "--zoom", "2", "--samples", "64K"});
    ASSERT_EQ(r.status, 0);
    const Camera camera = test::axisCamera(volume->info(), {64, 64}, 0, 0, 2);
    const std::string bits = std::to_string(positionBitsForView(volume->info(), camera));
    EXPECT_NE(r.out.find("positions    " + bits +
                         " bits per axis resolve a quarter pixel (the "
                         "cloud stores 16)"),
              std::string::npos)
        << r.out;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        r.out, m, std::regex(R"(in image\s+(\d+) samples[^\n]*\nthis view\s+needs (\d+) samples)")))
        << r.out;
    const double share = std::stod(m[1].str()) / 65536.0;
    EXPECT_EQ(std::stoull(m[2].str()), samplesForOneGrayLevelInView({64, 64}, share));
}

}  // namespace
}  // namespace mcvr
