#include "core/render/scatter_anchors.h"

#include <sys/wait.h>

#include <cstdio>
#include <memory>
#include <sstream>

#include "core/util/error.h"

namespace mcvr {

namespace {

/// Single quotes for a shell, each ' inside closed, escaped and reopened.
std::string shellQuoted(const std::string& s) {
    std::string out = "'";
    for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::optional<AnchorFigure> parseRow(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    // The last nine fields are numbers and the order; the name is the rest.
    if (words.size() < 10) return std::nullopt;
    const size_t n = words.size() - 9;
    AnchorFigure f;
    for (size_t i = 0; i < n; ++i) f.variant += (i ? " " : "") + words[i];
    f.order = words[n];
    try {
        f.samples = std::stoull(words[n + 1]);
        f.side = std::stoi(words[n + 2]);
        f.threads = std::stoi(words[n + 3]);
        f.medianHz = std::stod(words[n + 5]);
        f.bestHz = std::stod(words[n + 6]);
    } catch (const std::exception&) {
        return std::nullopt;
    }
    return f;
}

}  // namespace

std::vector<AnchorFigure> parseAnchorTable(const std::string& text) {
    std::vector<AnchorFigure> rows;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        if (auto row = parseRow(line)) rows.push_back(*row);
    return rows;
}

std::optional<AnchorFigure> findAnchor(const std::vector<AnchorFigure>& rows,
                                       const std::string& variant, int side, int threads) {
    for (const AnchorFigure& f : rows)
        if (f.variant == variant && f.order == "shuf" && f.side == side && f.threads == threads)
            return f;
    return std::nullopt;
}

std::vector<AnchorFigure> runAnchors(const std::filesystem::path& script, int repeats) {
    const std::string command =
        "bash " + shellQuoted(script.string()) + " '' " + std::to_string(repeats) + " 2>&1";
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
    if (!pipe) throw Error("cannot start " + script.string());
    std::string text;
    char buffer[4096];
    for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe.get())) > 0;)
        text.append(buffer, n);
    const int status = pclose(pipe.release());
    const std::vector<AnchorFigure> rows = parseAnchorTable(text);
    if (status != 0 || rows.empty()) {
        const size_t end = text.find_last_not_of('\n');
        const size_t start = end == std::string::npos ? 0 : text.rfind('\n', end) + 1;
        const std::string last =
            end == std::string::npos ? "" : text.substr(start, end + 1 - start);
        throw Error(script.string() + " " +
                    (status != 0
                         ? "failed (exit status " +
                               std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")"
                         : "printed no table") +
                    (last.empty() ? "" : ": " + last) +
                    "; run it by hand to see why, or bench without anchors");
    }
    return rows;
}

}  // namespace mcvr
