// What `mcvr-server render` leaves on disk when it cannot render: no image
// of an empty cloud (whose estimates would all be 0/0), and the display
// image and its float EXR together or not at all.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/cloud/cloud_writer.h"
#include "tests/core/cloud/cloud_fixtures.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/support/child_process.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;

class RenderCommand : public testing::Test {
  protected:
    static void SetUpTestSuite() {
        cloudDir_ = new test::TempDir;
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE, "preprocess " MCVR_SOURCE_DIR "/data/engine.nhdr --samples 4K -o '" +
                                 cloud().string() + "'");
        ASSERT_EQ(run.exitCode, 0) << run.output;
    }
    static void TearDownTestSuite() { delete cloudDir_; }
    static fs::path cloud() { return *cloudDir_ / "engine.mcpc"; }

    test::ProgramRun render(const std::string& args) {
        return test::runProgram(MCVR_SERVER_EXE, "render '" + cloud().string() + "' " + args);
    }

    static inline test::TempDir* cloudDir_ = nullptr;
    test::TempDir dir_;
};

TEST_F(RenderCommand, NoSamplesIsRefusedRatherThanReportedAsNotANumber) {
    const fs::path empty = *cloudDir_ / "empty.mcpc";
    saveCloud(empty, test::makeCloud(0));
    const test::ProgramRun run = test::runProgram(
        MCVR_SERVER_EXE, "render '" + empty.string() + "' -o '" + (dir_ / "q.png").string() + "'");
    EXPECT_EQ(run.exitCode, 2) << run.output;
    EXPECT_NE(run.output.find("no samples to render"), std::string::npos) << run.output;
    EXPECT_EQ(run.output.find("nan"), std::string::npos) << run.output;
    EXPECT_TRUE(fs::is_empty(dir_.path()));
}

TEST_F(RenderCommand, AFloatImageThatCannotBeWrittenKeepsTheDisplayImageOut) {
    const test::ProgramRun run =
        render("-o '" + (dir_ / "q.png").string() + "' --float /dev/null/q.exr --size 32x32");
    EXPECT_NE(run.exitCode, 0) << run.output;
    EXPECT_NE(run.output.find("/dev/null/q.exr"), std::string::npos) << run.output;
    EXPECT_TRUE(fs::is_empty(dir_.path())) << "q.png was written without q.exr";
    const test::ProgramRun both = render("-o '" + (dir_ / "q.png").string() + "' --float '" +
                                         (dir_ / "q.exr").string() + "' --size 32x32");
    EXPECT_EQ(both.exitCode, 0) << both.output;
    EXPECT_TRUE(fs::exists(dir_ / "q.png"));
    EXPECT_TRUE(fs::exists(dir_ / "q.exr"));
}

TEST_F(RenderCommand, AnImageFormatThatFailsLeavesNoTemporary) {
    // GIF holds no single-channel image: OpenImageIO creates the file, then
    // refuses to open it for writing.
    const test::ProgramRun run = render("-o '" + (dir_ / "x.gif").string() + "' --size 32x32");
    EXPECT_EQ(run.exitCode, 2) << run.output;
    EXPECT_NE(run.output.find("x.gif"), std::string::npos) << run.output;
    EXPECT_TRUE(fs::is_empty(dir_.path()));
}

}  // namespace
}  // namespace mcvr
