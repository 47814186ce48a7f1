// The evaluation charts from a build folder outside the source tree: a copy
// of the built mcvr-server in a folder of its own, run from another, finds
// the chart scripts in the source tree it was configured from.

#include "tests/install/install_fixture.h"
#include "tests/support/plotting_python.h"

namespace mcvr::test {
namespace {

namespace fs = std::filesystem;

using ChartScripts = InstallFixture;

TEST_F(ChartScripts, ACopyOfTheBuiltServerElsewhereDrawsTheEvalCharts) {
    if (!plottingPython()) GTEST_SKIP() << kNoPlottingPython;
    const fs::path exe = dir_ / "bin" / "mcvr-server";
    fs::create_directories(exe.parent_path());
    fs::copy_file(MCVR_SERVER_EXE, exe);
    expectCharts(runEval(exe));
}

}  // namespace
}  // namespace mcvr::test
