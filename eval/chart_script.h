#pragma once
// Charts of the evaluation commands: a matplotlib script from bench/ run on
// the CSV a command wrote, or, where that cannot run, the command line that
// draws them later.

#include <filesystem>
#include <string>

namespace mcvr {

/// Runs `python3 bench/SCRIPT CSV`: the script from $MCVR_PLOT_EVAL's folder,
/// else the installed share/mcvr/bench beside the executable's bin/, else the
/// bench/ of the source tree the build was configured from; python3 with
/// matplotlib from $MCVR_PYTHON, PATH or /usr/bin. When either is missing it
/// prints what to install and the command to run; a failing script is a
/// warning, never an error: the CSV is the result, the charts show it.
void drawCharts(const std::string& script, const std::filesystem::path& csv);

}  // namespace mcvr
