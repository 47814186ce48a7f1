// The evaluation charts from a build folder outside the source tree: a copy
// of the built mcvr-server in a folder of its own, run from another, finds
// the chart scripts in the source tree it was configured from.

#include "tests/install/install_fixture.h"
#include "tests/support/plotting_python.h"

namespace mcvr::test {
namespace {

namespace fs = std::filesystem;

class ChartScripts : public InstallFixture {
  protected:
    fs::path copyOfTheServer() const {
        const fs::path exe = dir_ / "bin" / "mcvr-server";
        fs::create_directories(exe.parent_path());
        fs::copy_file(MCVR_SERVER_EXE, exe);
        return exe;
    }
};

TEST_F(ChartScripts, ACopyOfTheBuiltServerElsewhereDrawsTheEvalCharts) {
    if (!plottingPython()) GTEST_SKIP() << kNoPlottingPython;
    expectCharts(runEval(copyOfTheServer()));
}

// The chart script's own line follows the command's, even through a pipe.
TEST_F(ChartScripts, ACopyOfTheBuiltServerElsewhereDrawsTheBytesChart) {
    if (!plottingPython()) GTEST_SKIP() << kNoPlottingPython;
    const ProgramRun run =
        runOnPhantom(copyOfTheServer(), "eval-bytes", "--size 16x16 --samples 64K --orbit 2");
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const fs::path png = out() / "bytes_vs_error.png";
    ASSERT_TRUE(fs::exists(png)) << run.output;
    EXPECT_GT(fs::file_size(png), 10000u);
    EXPECT_LT(run.output.find("wrote " + (out() / "bytes.csv").string()),
              run.output.find("wrote " + png.string()))
        << run.output;
}

}  // namespace
}  // namespace mcvr::test
