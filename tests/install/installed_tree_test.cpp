// `cmake --install` of this build into a temporary prefix: both executables,
// the web viewer and the chart scripts land there, the installed `serve`
// finds the viewer and the installed `eval` draws with the installed scripts.

#include <signal.h>
#include <sys/stat.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/install/install_fixture.h"
#include "tests/server/http_test_client.h"
#include "tests/support/plotting_python.h"

namespace mcvr::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

bool executable(const fs::path& path) {
    struct stat s {};
    return ::stat(path.c_str(), &s) == 0 && S_ISREG(s.st_mode) && (s.st_mode & S_IXUSR);
}

class InstalledTree : public InstallFixture {
  protected:
    void SetUp() override {
        const ProgramRun run =
            runProgram(MCVR_CMAKE_COMMAND,
                       "--install '" MCVR_BUILD_DIR "' --prefix '" + prefix().string() + "'");
        ASSERT_EQ(run.exitCode, 0) << run.output;
    }

    fs::path prefix() const { return dir_ / "prefix"; }
    fs::path server() const { return prefix() / "bin" / "mcvr-server"; }
    fs::path share() const { return prefix() / "share" / "mcvr"; }
};

TEST_F(InstalledTree, HoldsBothExecutablesTheViewerAndTheChartScripts) {
    EXPECT_TRUE(executable(server()));
    EXPECT_TRUE(executable(prefix() / "bin" / "mcvr-client"));
    for (const char* file : {"index.html", "viewer.js", "viewer.css"})
        EXPECT_EQ(fileContents(share() / "web" / file),
                  fileContents(fs::path(MCVR_SOURCE_DIR) / "server" / "web" / file))
            << file;
    for (const char* script : {"plot_eval.py", "plot_bytes.py", "plot_fig4.py", "plot_for_size.py"})
        EXPECT_EQ(fileContents(share() / "bench" / script),
                  fileContents(fs::path(MCVR_SOURCE_DIR) / "bench" / script))
            << script;
    const ProgramRun client = runProgram((prefix() / "bin" / "mcvr-client").string(), "--help");
    EXPECT_EQ(client.exitCode, 0) << client.output;
}

TEST_F(InstalledTree, ServeFindsTheInstalledViewer) {
    const fs::path data = dir_ / "data", cache = dir_ / "cache";
    fs::create_directories(data);
    Child child = startChild(server().string(), {"serve", "--data", data.string(), "--cache",
                                                 cache.string(), "--port", "0"});
    const std::string listening = readLineWith(child.err, "\"listening\"");
    ASSERT_FALSE(listening.empty());
    const nlohmann::json j = nlohmann::json::parse(listening);
    EXPECT_EQ(fs::path(j["web"].get<std::string>()), fs::canonical(share() / "web"));
    const HttpReply page = httpGet(j["port"].get<uint16_t>(), "/");
    EXPECT_EQ(page.status, 200);
    EXPECT_EQ(page.body, fileContents(share() / "web" / "index.html"));
    kill(child.pid, SIGTERM);
    EXPECT_EQ(waitExit(child.pid, 10s), 0);
    std::fclose(child.err);
}

// The installed script is marked so that the charts are known to come
// from it rather than from the source tree the build also knows.
TEST_F(InstalledTree, EvalDrawsTheChartsWithTheInstalledScripts) {
    if (!plottingPython()) GTEST_SKIP() << kNoPlottingPython;
    std::ofstream(share() / "bench" / "plot_eval.py", std::ios::app)
        << "\nopen(os.path.join(os.path.dirname(sys.argv[1]), 'installed_script_ran'), 'w')\n";
    const ProgramRun run = runEval(server());
    expectCharts(run);
    EXPECT_TRUE(fs::exists(out() / "installed_script_ran")) << run.output;
}

}  // namespace
}  // namespace mcvr::test
