#include "eval/chart_script.h"

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

namespace mcvr {
namespace {

namespace fs = std::filesystem;

std::optional<fs::path> findScript(const std::string& script) {
    if (const char* env = std::getenv("MCVR_PLOT_EVAL")) {
        const fs::path dir = fs::path(env).parent_path();
        if (fs::exists(dir / script)) return dir / script;
    }
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return std::nullopt;
    for (fs::path dir = exe.parent_path(); !dir.empty() && dir != dir.root_path();
         dir = dir.parent_path())
        for (const fs::path& rel : {fs::path("bench") / script, fs::path("share/mcvr") / script})
            if (fs::exists(dir / rel)) return dir / rel;
    return std::nullopt;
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
        std::printf("charts: %s; draw them with\n  python3 bench/%s %s\n",
                    !python ? "no python3 with matplotlib (Debian: apt-get install "
                              "python3-matplotlib)"
                            : ("bench/" + script + " not found beside the executable").c_str(),
                    script.c_str(), csv.string().c_str());
        return;
    }
    const std::string cmd = *python + " '" + path->string() + "' '" + csv.string() + "'";
    if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "warning: the chart script failed: %s\n", cmd.c_str());
}

}  // namespace mcvr
