#pragma once
// The bare scatter loops a renderer's speed is held to, measured by an
// outside program (../shared/anchors/run.sh where the project sits beside
// its shared folder): X-ray counts of shuffled 16-bit points and their
// shaded splats, timed on the same machine in the same run as the
// renderer, so that the ratio between the two is what a report quotes.
// This runs the program and reads its table; the project builds and its
// bench runs without it.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace mcvr {

/// One row of the anchors' table.
struct AnchorFigure {
    std::string variant;  ///< e.g. "b xray u16 xyz"
    std::string order;    ///< "shuf" or "sort"
    uint64_t samples = 0;
    int side = 0;  ///< square images of side x side pixels
    int threads = 0;
    double medianHz = 0.0;
    double bestHz = 0.0;
};

/// The rows of a table as run.sh prints it (a header line, then one line per
/// variant: name, order, samples, side, threads, bytes a point, median and
/// best Hz, GB/s, million points a second); lines of another shape are
/// skipped.
std::vector<AnchorFigure> parseAnchorTable(const std::string& text);

/// The row of `variant` (order "shuf") at `side` and `threads`, if any.
std::optional<AnchorFigure> findAnchor(const std::vector<AnchorFigure>& rows,
                                       const std::string& variant, int side, int threads);

/// Runs `script` with `repeats` repetitions (its default volume) and returns
/// its table. Throws Error naming the script and its exit status, with its
/// last output line, when it fails or prints no rows.
std::vector<AnchorFigure> runAnchors(const std::filesystem::path& script, int repeats);

}  // namespace mcvr
