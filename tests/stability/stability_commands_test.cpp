// The stability cases that go through the offline commands on real files:
// the warning and estimate render prints with too few samples, what it
// reports at --zoom 8, the empty volume's error from every method, and the
// sample count and precision preprocess --for-size stores. A separate
// executable, because the commands link OpenImageIO, whose start-up every
// test process would otherwise pay.

#include <cmath>
#include <numeric>
#include <regex>

#include <gtest/gtest.h>

#include "core/cloud/cloud_reader.h"
#include "core/image/image_quantization.h"
#include "core/reference/axis_projection.h"
#include "core/reference/fourier_projector.h"
#include "core/reference/reconstructed_density.h"
#include "core/render/view_budget.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
#include "server/commands/commands.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/stability/stability_support.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

template <typename F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

// The warning and the printed estimate, through the command on a real file.
TEST(TooFewSamples, RenderWarnsAndPrintsTheNoise) {
    test::TempDir dir;
    auto volume = test::smoothBlob();
    const std::string path = (dir / "blob.nrrd").string(), png = (dir / "blob.png").string();
    test::writeNrrd(path, *volume);
    const test::CommandOutput few = test::runCommand(
        runRender, {"render", path, "-o", png, "--size", "32x32", "--samples", "4K"});
    ASSERT_EQ(few.status, 0);
    test::report("too few samples: render says: %s", few.err.c_str());
    EXPECT_NE(few.err.find("warning: 4096 samples are fewer than the"), std::string::npos)
        << few.err;
    EXPECT_NE(few.err.find("noise is reported above, not hidden"), std::string::npos);
    std::smatch m;
    const std::string out = few.out;
    ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(rms error\s+([0-9.]+) gray levels)")))
        << out;
    EXPECT_GT(std::stod(m[1].str()), 4.0) << out;

    const test::CommandOutput enough = test::runCommand(
        runRender, {"render", path, "-o", png, "--size", "32x32", "--samples", "auto"});
    ASSERT_EQ(enough.status, 0);
    EXPECT_EQ(enough.err.find("warning"), std::string::npos) << enough.err;
    ASSERT_TRUE(std::regex_search(enough.out, m, std::regex(R"(rms error\s+([0-9.]+) gray)")));
    test::report("too few samples: at Eq. 17's count the render estimates %s gray levels",
                 m[1].str().c_str());
    EXPECT_LT(std::stod(m[1].str()), 1.0) << enough.out;
}

// What render prints at --zoom 8, on a real file.
TEST(Zoom, RenderReportsSamplesInTheImageAndTheirBudget) {
    test::TempDir dir;
    auto volume = test::uniformCube();
    const std::string path = (dir / "cube.nrrd").string();
    test::writeNrrd(path, *volume);
    const test::CommandOutput r =
        test::runCommand(runRender, {"render", path, "-o", (dir / "z.png").string(), "--size",
                                     "32x32", "--zoom", "8", "--samples", "1M"});
    ASSERT_EQ(r.status, 0);
    test::report("zoom: render --zoom 8 prints:\n%s", r.out.c_str());
    std::smatch m;
    ASSERT_TRUE(
        std::regex_search(r.out, m, std::regex(R"(in image\s+(\d+) samples \(([0-9.]+) %)")))
        << r.out;
    const Camera camera = test::axisCamera(volume->info(), {32, 32}, 0, 0, 8.0);
    const std::vector<double> exact = exactAxisImage(*volume, KernelType::Tent, camera);
    const double share = std::accumulate(exact.begin(), exact.end(), 0.0);
    const double sd = std::sqrt(double(1 << 20) * share * (1 - share));
    EXPECT_NEAR(std::stod(m[1].str()), double(1 << 20) * share, 5 * sd);
    EXPECT_NE(r.out.find("at zoom 8, B = 4 keeps the gray levels of zoom 1 and needs"),
              std::string::npos);
}

TEST(EmptyVolume, EveryMethodRefusesItNamingTheFile) {
    test::TempDir dir;
    const std::string path = (dir / "empty.nrrd").string();
    test::writeNrrd(path,
                    *test::makeVolume(8, 8, 8, [](int64_t, int64_t, int64_t) { return 0.f; }));
    const std::string png = (dir / "empty.png").string();
    const std::string cloud = (dir / "empty.mcpc").string();
    const auto volume = readAll(*openVolume(path));
    const Camera camera = test::axisCamera(volume->info(), {8, 8});
    const std::vector<std::pair<const char*, std::string>> messages = {
        {"preprocess", errorOf([&] {
             test::runCommand(runPreprocess, {"preprocess", path, "-o", cloud, "--samples", "1K"});
         })},
        {"render", errorOf([&] {
             test::runCommand(runRender, {"render", path, "-o", png});
         })},
        {"exact reference", errorOf([&] { exactAxisImage(*volume, KernelType::Tent, camera); })},
        {"ray caster", errorOf([&] { ReconstructedDensity(*volume, KernelType::Tent); })},
        {"fourier", errorOf([&] { FourierProjector(*volume, KernelType::Tent); })},
    };
    for (const auto& [who, message] : messages) {
        test::report("empty volume: %s: %s", who, message.c_str());
        EXPECT_NE(message.find(path), std::string::npos) << who << ": " << message;
        EXPECT_NE(message.find("every sample is"), std::string::npos) << who << ": " << message;
    }
    EXPECT_FALSE(std::filesystem::exists(cloud));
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
    const uint64_t needed = std::stoull(m[2].str());
    EXPECT_EQ(needed, samplesForOneGrayLevelInView({64, 64}, share));

    // At the count it names, the image errs what the first render foretold:
    // one gray level at most, and about one, since with every p small
    // mean p (1 - p) is about share / (W H) whatever the image looks like.
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(would then err about ([0-9.]+))")));
    const double foretold = std::stod(m[1].str());
    const test::CommandOutput again =
        test::runCommand(runRender, {"render", path, "-o", (dir / "l.png").string(), "--size",
                                     "64x64", "--zoom", "2", "--samples", std::to_string(needed)});
    ASSERT_TRUE(std::regex_search(again.out, m, std::regex(R"(rms error\s+([0-9.]+) gray)")));
    test::report(
        "render budget: 64K samples foretell %.3f gray levels at the %llu the view "
        "needs; rendering that many estimates %s",
        foretold, (unsigned long long)needed, m[1].str().c_str());
    EXPECT_NEAR(std::stod(m[1].str()) / foretold, 1.0, 0.03);
    EXPECT_LE(std::stod(m[1].str()), 1.0005);
    EXPECT_EQ(again.err.find("warning"), std::string::npos) << again.err;
}

}  // namespace
}  // namespace mcvr
