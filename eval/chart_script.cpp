#include "eval/chart_script.h"

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

namespace mcvr {
namespace {

namespace fs = std::filesystem;

// The folders that may hold the chart scripts, in the order they are tried:
// the one $MCVR_PLOT_EVAL names, the installed tree's share/mcvr/bench
// beside the executable's bin/, then the source tree the build was
// configured from (a build folder anywhere, the sources still in place).
std::vector<fs::path> scriptFolders() {
    std::vector<fs::path> dirs;
    if (const char* env = std::getenv("MCVR_PLOT_EVAL"))
        dirs.push_back(fs::path(env).parent_path());
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) dirs.push_back(exe.parent_path() / MCVR_SCRIPTS_FROM_BIN);
    dirs.push_back(fs::path(MCVR_SOURCE_DIR) / "bench");
    return dirs;
}

std::optional<fs::path> findScript(const std::string& script) {
    for (const fs::path& dir : scriptFolders()) {
        std::error_code ec;
        if (fs::is_regular_file(dir / script, ec)) return (dir / script).lexically_normal();
    }
    return std::nullopt;
}

std::string notFoundReason(const std::string& script) {
    std::string text = script + " is in none of";
    for (const fs::path& dir : scriptFolders()) text.append(" ").append(dir.lexically_normal());
    return text + " (set MCVR_PLOT_EVAL to its path)";
}

std::optional<std::string> plottingPython() {
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("MCVR_PYTHON")) candidates.push_back(env);
    candidates.push_back("python3");
    candidates.push_back("/usr/bin/python3");
    for (const std::string& py : candidates)
        if (std::system((py + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) == 0) return py;
    return std::nullopt;
}

}  // namespace

void drawCharts(const std::string& script, const fs::path& csv) {
    const auto path = findScript(script);
    const auto python = plottingPython();
    if (!path || !python) {
        const std::string shown = path ? path->string() : "bench/" + script;
        std::printf("charts: %s; draw them with\n  python3 %s %s\n",
                    !python ? "no python3 with matplotlib (Debian: apt-get install "
                              "python3-matplotlib)"
                            : notFoundReason(script).c_str(),
                    shown.c_str(), csv.string().c_str());
        return;
    }
    const std::string cmd = *python + " '" + path->string() + "' '" + csv.string() + "'";
    // The script's lines come after the command's own, even through a pipe.
    std::fflush(stdout);
    if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "warning: the chart script failed: %s\n", cmd.c_str());
}

}  // namespace mcvr
