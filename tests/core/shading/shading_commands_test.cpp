// The offline commands with the shading options, run as a user runs them on
// real files in a temporary folder: preprocess --normals / --surface-enhance,
// render --mode shaded|depth with lights from options and a scene file,
// colour PNG and three-channel EXR output, and the errors a user can act on.

#include <cmath>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "core/cloud/cloud_reader.h"
#include "core/image/image_io.h"
#include "core/render/weighted_accumulator.h"
#include "core/shading/normal_pass.h"
#include "core/shading/shading_table.h"
#include "core/shading/surface_enhancement.h"
#include "core/util/error.h"
#include "server/commands/commands.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

/// Runs a subcommand with argv[0] = its name.
int run(int (*command)(int, char**), std::vector<std::string> words) {
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    return command(int(argv.size()), argv.data());
}

/// A 16 x 14 x 12 float NRRD (attached header) of a smooth blob.
std::string writeBlob(const test::TempDir& dir) {
    std::string bytes =
        "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 14 12\nspacings: 1 1.2 0.9\n"
        "endian: little\nencoding: raw\n\n";
    for (int k = 0; k < 12; ++k)
        for (int j = 0; j < 14; ++j)
            for (int i = 0; i < 16; ++i) {
                const float f =
                    float(std::exp(-((i - 8.0) * (i - 8.0) / 16 + (j - 6.0) * (j - 6.0) / 9 +
                                     (k - 5.5) * (k - 5.5) / 12)));
                char raw[4];
                std::memcpy(raw, &f, 4);
                bytes.append(raw, 4);
            }
    const std::string path = (dir / "blob.nrrd").string();
    test::writeFile(path, bytes);
    return path;
}

std::string message(int (*command)(int, char**), std::vector<std::string> words) {
    try {
        run(command, std::move(words));
    } catch (const ArgumentError& e) {
        return e.what();
    }
    return "(no error)";
}

class ShadingCommands : public testing::Test {
  protected:
    void SetUp() override {
        volume = writeBlob(dir);
        shaded = (dir / "shaded.mcpc").string();
        xray = (dir / "xray.mcpc").string();
        ASSERT_EQ(run(runPreprocess,
                      {"preprocess", volume, "-o", shaded, "--samples", "64K", "--normals"}),
                  0);
        ASSERT_EQ(run(runPreprocess, {"preprocess", volume, "-o", xray, "--samples", "64K"}), 0);
    }

    test::TempDir dir;
    std::string volume, shaded, xray;
};

TEST_F(ShadingCommands, PreprocessStoresNormalsOnlyWhenAsked) {
    EXPECT_EQ(CloudReader(std::filesystem::path(shaded)).header().attributes,
              std::vector<std::string>{kNormalAttribute});
    EXPECT_TRUE(CloudReader(std::filesystem::path(xray)).header().attributes.empty());
    const std::string enhanced = (dir / "enhanced.mcpc").string();
    ASSERT_EQ(run(runPreprocess, {"preprocess", volume, "-o", enhanced, "--samples", "16K",
                                  "--surface-enhance", "--method", "hybrid"}),
              0);
    EXPECT_TRUE(isSurfaceEnhanced(CloudReader(std::filesystem::path(enhanced)).header()));
}

TEST_F(ShadingCommands, ShadedRenderWritesColourPngAndTheWeightedShareAsExr) {
    const std::string png = (dir / "s.png").string(), exr = (dir / "s.exr").string();
    ASSERT_EQ(run(runRender, {"render", shaded, "-o", png, "--float", exr, "--mode", "shaded",
                              "--size", "32x24", "--light", "0,0,-1,1,0.5,0.25", "--light",
                              "1,0,0,0,0,1", "--ambient", "0.1,0,0", "--brightness", "1/5"}),
              0);
    const ImageData<uint8_t> eight = readImage8(png);
    EXPECT_EQ(eight.channels, 3);
    EXPECT_EQ(eight.size(), (ImageSize{32, 24}));
    const ImageData<float> image = readImageFloat(exr);
    ASSERT_EQ(image.channels, 3);

    // The same image straight from the library.
    const PointCloud cloud = readCloud(std::filesystem::path(shaded));
    ShadingScene scene;
    scene.lights = {{{0, 0, -1}, {1, 0.5, 0.25}}, {{1, 0, 0}, {0, 0, 1}}};
    scene.ambient = {0.1, 0, 0};
    const ShadingTable table(scene);
    WeightedAccumulator acc({32, 24}, 3);
    acc.add(cloud.header(), cloud.positions(), cloud.attribute(0),
            Camera(cloud.header().volume, {}, {32, 24}), {&table, {}});
    EXPECT_EQ(image.data, acc.intensity());
    EXPECT_EQ(eight.data, quantize(acc, 0.2));
}

TEST_F(ShadingCommands, DepthModeIsOneChannelAndSceneFilesApply) {
    const std::string exr = (dir / "d.exr").string(), png = (dir / "d.png").string();
    ASSERT_EQ(run(runRender, {"render", xray, "-o", png, "--float", exr, "--mode", "depth",
                              "--size", "20x20", "--depth-cue", "exp", "--depth-strength", "2"}),
              0);
    const ImageData<float> depth = readImageFloat(exr);
    EXPECT_EQ(depth.channels, 1);
    EXPECT_EQ(readImage8(png).channels, 1);
    // Without --brightness: 1/16 over the cue's mean weight (1 - e^-4) / 4.
    EXPECT_EQ(readImage8(png).data, quantize(depth.data, {20, 20}, 0.25 / (1 - std::exp(-4.0))));

    const std::string scene = (dir / "scene.json").string();
    test::writeFile(scene, R"({"lights": [{"direction": [0, 1, 0], "color": [0, 1, 0]}],
                               "depthCue": {"kind": "linear"}})");
    const std::string a = (dir / "a.exr").string(), b = (dir / "b.exr").string();
    ASSERT_EQ(run(runRender, {"render", shaded, "-o", (dir / "a.png").string(), "--float", a,
                              "--mode", "shaded", "--size", "20x20", "--scene", scene}),
              0);
    ASSERT_EQ(run(runRender,
                  {"render", shaded, "-o", (dir / "b.png").string(), "--float", b, "--mode",
                   "shaded", "--size", "20x20", "--light", "0,1,0,0,1,0", "--depth-cue", "linear"}),
              0);
    EXPECT_EQ(readImageFloat(a).data, readImageFloat(b).data);
}

TEST_F(ShadingCommands, RenderOfAVolumeComputesNormalsInMemory) {
    const std::string exr = (dir / "v.exr").string();
    ASSERT_EQ(
        run(runRender, {"render", volume, "-o", (dir / "v.png").string(), "--float", exr, "--mode",
                        "shaded", "--size", "16x16", "--samples", "32K", "--surface-enhance"}),
        0);
    double sum = 0.0;
    for (float v : readImageFloat(exr).data) sum += v;
    EXPECT_GT(sum, 0.1);
}

TEST_F(ShadingCommands, ErrorsSayWhatToDo) {
    const std::string png = (dir / "e.png").string();
    EXPECT_NE(message(runRender, {"render", xray, "-o", png, "--mode", "shaded"})
                  .find("has no normals: preprocess with --normals"),
              std::string::npos);
    EXPECT_NE(message(runRender, {"render", xray, "-o", png, "--light", "0,0,1,1,1,1"})
                  .find("--mode shaded"),
              std::string::npos);
    EXPECT_NE(message(runRender, {"render", xray, "-o", png, "--depth-cue", "linear"})
                  .find("--mode depth"),
              std::string::npos);
    EXPECT_NE(
        message(runRender, {"render", xray, "-o", png, "--mode", "depth", "--depth-cue", "off"})
            .find("--depth-cue linear or exp"),
        std::string::npos);
    EXPECT_NE(message(runRender,
                      {"render", shaded, "-o", png, "--mode", "shaded", "--light", "0,0,1,1,1"})
                  .find("expected 6"),
              std::string::npos);
    EXPECT_NE(
        message(runRender, {"render", shaded, "-o", png, "--mode", "shaded", "--surface-enhance"})
            .find("is a cloud"),
        std::string::npos);
    EXPECT_NE(message(runRender,
                      {"render", shaded, "-o", png, "--mode", "shaded", "--light", "0,0,0,1,1,1"})
                  .find("non-zero"),
              std::string::npos);
    EXPECT_NE(message(runRender, {"render", shaded, "-o", png, "--mode", "fancy"}).find("xray"),
              std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(png));
}

}  // namespace
}  // namespace mcvr
