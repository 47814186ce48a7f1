#pragma once
// A one-line progress bar on standard error for long work (preprocessing,
// streaming). It draws only on a terminal, so logs and pipes stay clean.

#include <chrono>
#include <string>

namespace mcvr {

class ProgressBar {
public:
    /// `enabled` defaults to whether standard error is a terminal.
    explicit ProgressBar(std::string label);
    ProgressBar(std::string label, bool enabled);
    ~ProgressBar();

    /// Shows the fraction done (0..1) and an optional note ("12.3 MB/s").
    void update(double fraction, const std::string& note = {});
    /// Clears the line; later updates draw it again.
    void finish();

private:
    std::string label_;
    bool enabled_;
    bool drawn_ = false;
    int lastPermille_ = -1;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace mcvr
