#pragma once
// What the install tests share: a temporary folder, the small phantom
// volume of the evaluation tests, and `mcvr-server eval` run to its end
// by an executable at a given path, from a folder of the test's own.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/core/reference/eval_test_files.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/support/child_process.h"

namespace mcvr::test {

class InstallFixture : public testing::Test {
  protected:
    /// `exe eval` on the phantom with a few small images of one sampler,
    /// run from a folder that holds nothing else; its charts go to out().
    ProgramRun runEval(const std::filesystem::path& exe) const {
        return runOnPhantom(exe, "eval",
                            "--size 16x16 --samples 1K,4K,16K --methods mc,qmc --views 0,0 "
                            "--repeat 1");
    }

    /// `exe COMMAND PHANTOM --out OUT ARGS`, run from a folder that holds
    /// nothing else.
    ProgramRun runOnPhantom(const std::filesystem::path& exe, const std::string& command,
                            const std::string& args) const {
        const std::filesystem::path cwd = dir_ / "elsewhere";
        std::filesystem::create_directories(cwd);
        const std::filesystem::path volume = writeVolume(dir_.path());
        return runProgram(
            "cd '" + cwd.string() + "' && '" + exe.string() + "'",
            command + " '" + volume.string() + "' --out '" + out().string() + "' " + args);
    }

    std::filesystem::path out() const { return dir_ / "out"; }

    /// Whether `run` drew both charts of eval into out().
    void expectCharts(const ProgramRun& run) const {
        ASSERT_EQ(run.exitCode, 0) << run.output;
        for (const char* png : {"error_vs_time.png", "error_vs_samples.png"}) {
            ASSERT_TRUE(std::filesystem::exists(out() / png)) << png << "\n" << run.output;
            EXPECT_GT(std::filesystem::file_size(out() / png), 10000u) << png;
        }
    }

    TempDir dir_;
};

}  // namespace mcvr::test
