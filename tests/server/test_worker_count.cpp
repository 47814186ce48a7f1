// Preprocessing writes the same cloud, byte for byte, whatever the number of
// workers: the loops that split the work (static parts, and the balanced
// loop that moves work between workers as they finish) must not leave a
// trace in the samples. The worker count is read once per process
// (MCVR_THREADS), so each count runs the real executable on its own.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/core/volume/volume_test_files.h"
#include "tests/support/child_process.h"

namespace mcvr {
namespace {

// The cloud `mcvr-server preprocess` writes for the embedded engine with `workers` threads,
// in format v1: every sample's position as drawn, not only its cell.
std::string cloudWithWorkers(const std::filesystem::path& dir, int workers,
                             const std::string& options) {
    const std::filesystem::path out = dir / (std::to_string(workers) + "_workers.mcpc");
    std::string exe = "MCVR_THREADS=";
    exe.append(std::to_string(workers)).append(" ").append(MCVR_SERVER_EXE);
    std::string args =
        "preprocess " MCVR_SOURCE_DIR "/data/engine.nhdr --samples 256K --format v1 -o ";
    args.append(out.string()).append(" ").append(options);
    const test::ProgramRun run = test::runProgram(exe, args);
    EXPECT_EQ(run.exitCode, 0) << run.output;
    return test::fileContents(out);
}

TEST(WorkerCount, EveryMethodWritesTheSameCloudOnOneTwoOrThreeWorkers) {
    test::TempDir dir;
    for (const std::string options :
         {"--method mc", "--method hybrid", "--method qmc", "--method qmc --kernel bspline"}) {
        const std::string one = cloudWithWorkers(dir.path(), 1, options);
        ASSERT_GT(one.size(), 256u * 1024u * 6u) << options;
        EXPECT_TRUE(cloudWithWorkers(dir.path(), 2, options) == one) << options << ", 2 workers";
        EXPECT_TRUE(cloudWithWorkers(dir.path(), 3, options) == one) << options << ", 3 workers";
    }
}

}  // namespace
}  // namespace mcvr
