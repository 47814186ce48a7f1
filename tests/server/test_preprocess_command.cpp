// `mcvr-server preprocess` writes format v2 unless told --format v1: set-coded
// chunks at a quarter of a voxel, 4K samples first and doubling up to the
// --chunk size, byte for byte what `--format v2` writes; v2's own options are
// refused beside --format v1.

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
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

// Whether a file of `dir` is a temporary one (OUT.tmp-XXXX).
bool holdsTemporary(const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
    return false;
}

TEST(PreprocessInterrupted, LeavesNoTemporaryFileBehind) {
    for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
        test::TempDir dir;
        const test::Child child = test::startChild(
            MCVR_SERVER_EXE, {"preprocess", MCVR_SOURCE_DIR "/data/engine.nhdr", "--samples", "32M",
                              "-o", (dir / "out.mcpc").string()});
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
        while (!holdsTemporary(dir.path()) && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        ASSERT_TRUE(holdsTemporary(dir.path())) << "no temporary file appeared";
        ::kill(child.pid, signal);
        EXPECT_EQ(test::waitExit(child.pid, std::chrono::seconds(30)), -1) << signal;
        std::fclose(child.err);
        EXPECT_TRUE(fs::is_empty(dir.path())) << "signal " << signal;
    }
}

}  // namespace
}  // namespace mcvr
