// `mcvr-server preprocess` writes format v2 unless told --format v1: set-coded
// chunks at a quarter of a voxel, 4K samples first and doubling up to the
// --chunk size, byte for byte what `--format v2` writes; v2's own options are
// refused beside --format v1.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/cloud/cloud_reader.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/support/child_process.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;

class PreprocessCommand : public testing::Test {
  protected:
    /// The cloud of the embedded engine that `preprocess ... OPTIONS` writes.
    fs::path preprocess(const std::string& name, const std::string& options) {
        const fs::path out = dir_ / name;
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE, "preprocess " MCVR_SOURCE_DIR "/data/engine.nhdr --samples 64K -o '" +
                                 out.string() + "' " + options);
        EXPECT_EQ(run.exitCode, 0) << run.output;
        output_ = run.output;
        return out;
    }

    test::TempDir dir_;
    std::string output_;
};

TEST_F(PreprocessCommand, WritesSetCodedVersionTwoByDefault) {
    const fs::path cloud = preprocess("default.mcpc", "");
    EXPECT_NE(output_.find("format       v2, set-coded at 1/4 voxel, chunks 4K..64K"),
              std::string::npos)
        << output_;
    const CloudHeader h = CloudReader(cloud).header();
    EXPECT_EQ(h.formatVersion, 2);
    EXPECT_EQ(h.chunkCoding, ChunkCoding::Set);
    EXPECT_EQ(h.precision, 0.25);
    EXPECT_EQ(h.chunkSchedule, (std::vector<uint32_t>{4096, 8192, 16384, 32768}));
    EXPECT_EQ(h.chunkSamples, 65536u);
    EXPECT_EQ(test::fileContents(cloud), test::fileContents(preprocess("v2.mcpc", "--format v2")));
}

TEST_F(PreprocessCommand, WritesVersionOneOnRequest) {
    const fs::path cloud = preprocess("v1.mcpc", "--format v1 --chunk 16K");
    const CloudHeader h = CloudReader(cloud).header();
    EXPECT_EQ(h.formatVersion, 1);
    EXPECT_EQ(h.chunkCoding, ChunkCoding::Plain);
    EXPECT_TRUE(h.chunkSchedule.empty());
    EXPECT_EQ(h.chunkSamples, 16384u);
    // 16-bit positions, 6 bytes a sample: more than twice the set-coded cloud.
    EXPECT_GT(fs::file_size(cloud), 6u * 65536u);
    EXPECT_GT(fs::file_size(cloud), 2 * fs::file_size(preprocess("v2.mcpc", "--chunk 16K")));
}

TEST_F(PreprocessCommand, RefusesTheOptionsOfVersionTwoBesideVersionOne) {
    for (const std::string option :
         {"--precision 1/8", "--for-size 64x64", "--chunk-schedule 4K..16K"}) {
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE, "preprocess " MCVR_SOURCE_DIR "/data/engine.nhdr -o '" +
                                 (dir_ / "x.mcpc").string() + "' --format v1 " + option);
        EXPECT_EQ(run.exitCode, 2) << option;
        EXPECT_NE(run.output.find("options of format v2"), std::string::npos) << run.output;
        EXPECT_FALSE(fs::exists(dir_ / "x.mcpc")) << option;
    }
    const test::ProgramRun help = test::runProgram(MCVR_SERVER_EXE, "preprocess --help");
    EXPECT_NE(help.output.find("(default v2)"), std::string::npos) << help.output;
}

TEST_F(PreprocessCommand, WritesAResidualCloudThatInfoAndRenderRead) {
    const fs::path cloud = preprocess("r.mcpc", "--residual 4");
    EXPECT_NE(output_.find("residual     K = 4 (block means), D/F = 0.24"), std::string::npos)
        << output_;
    CloudReader reader(cloud);
    EXPECT_EQ(reader.header().formatVersion, 3);
    EXPECT_EQ(reader.header().residual->factor, 4);
    ASSERT_TRUE(reader.coarse().has_value());
    EXPECT_EQ(reader.coarse()->dims, (std::array<int64_t, 3>{65, 65, 33}));

    const test::ProgramRun info =
        test::runProgram(MCVR_SERVER_EXE, "info '" + cloud.string() + "'");
    EXPECT_EQ(info.exitCode, 0) << info.output;
    EXPECT_NE(info.output.find("coarse grid  65x65x33 knots, section "), std::string::npos)
        << info.output;
    const test::ProgramRun render = test::runProgram(
        MCVR_SERVER_EXE, "render '" + cloud.string() + "' --size 32x32 --samples auto -o '" +
                             (dir_ / "r.png").string() + "'");
    EXPECT_EQ(render.exitCode, 0) << render.output;
    EXPECT_TRUE(fs::exists(dir_ / "r.png"));
    const test::ProgramRun shaded =
        test::runProgram(MCVR_SERVER_EXE, "render '" + cloud.string() + "' --mode shaded -o '" +
                                              (dir_ / "s.png").string() + "'");
    EXPECT_NE(shaded.exitCode, 0);
    EXPECT_NE(shaded.output.find("X-ray images only"), std::string::npos) << shaded.output;
}

TEST_F(PreprocessCommand, RefusesResidualCloudsItCannotDraw) {
    for (const std::string option :
         {"--residual 3", "--residual 2 --normals", "--residual 2 --kernel box"}) {
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE, "preprocess " MCVR_SOURCE_DIR "/data/engine.nhdr -o '" +
                                 (dir_ / "x.mcpc").string() + "' " + option);
        EXPECT_EQ(run.exitCode, 2) << option << ": " << run.output;
        EXPECT_FALSE(fs::exists(dir_ / "x.mcpc")) << option;
    }
}

}  // namespace
}  // namespace mcvr
