#include "core/util/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace mcvr {

ProgressBar::ProgressBar(std::string label) : ProgressBar(std::move(label), isatty(STDERR_FILENO) != 0) {}

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(double fraction, const std::string& note) {
    if (!enabled_) return;
    fraction = std::clamp(fraction, 0.0, 1.0);
    const int permille = int(fraction * 1000.0);
    if (permille == lastPermille_ && note.empty()) return;
    lastPermille_ = permille;
    constexpr int width = 30;
    const int filled = int(fraction * width);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::string bar(size_t(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r%s [%s] %5.1f%% %6.1fs %s\033[K", label_.c_str(), bar.c_str(),
                 fraction * 100.0, elapsed, note.c_str());
    std::fflush(stderr);
    drawn_ = true;
}

void ProgressBar::finish() {
    if (!drawn_) return;
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    drawn_ = false;
    lastPermille_ = -1;
}

}  // namespace mcvr
