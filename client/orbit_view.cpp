#include "client/orbit_view.h"

#include <algorithm>
#include <chrono>

namespace mcvr::client {

OrbitView::OrbitView(const CloudHeader& cloud, const ReceivedChunks& chunks, ViewParams view,
                     ImageSize size, double frameBudgetSeconds)
    : cloud_(cloud),
      chunks_(chunks),
      decoder_(cloud),
      view_(view),
      size_(size),
      budget_(frameBudgetSeconds),
      image_(size) {}

void OrbitView::drag(double dx, double dy) {
    if (dx == 0 && dy == 0) return;
    view_.azimuthDeg += kDegreesPerPixel * dx;
    view_.elevationDeg = std::clamp(view_.elevationDeg + kDegreesPerPixel * dy, -90.0, 90.0);
    moved_ = true;
}

// Chunks whose samples the last frames' rate draws within the budget; one
// chunk before any frame was timed.
size_t OrbitView::chunksForBudget() const {
    if (!rate_) return 1;
    return chunks_.chunksNear(uint64_t(*rate_ * budget_));
}

void OrbitView::draw(size_t end) {
    const auto start = std::chrono::steady_clock::now();
    const uint64_t before = image_.total();
    image_.addChunks(decoder_, chunks_.range(drawn_, end), Camera(cloud_.volume, view_, size_));
    drawn_ = end;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Frames of a few microseconds time the clock, not the drawing.
    if (seconds < 2e-5) return;
    const double rate = double(image_.total() - before) / seconds;
    rate_ = rate_ ? 0.5 * (*rate_ + rate) : rate;
}

bool OrbitView::update() {
    const size_t held = chunks_.count();
    if (moved_) {
        moved_ = false;
        const auto start = std::chrono::steady_clock::now();
        image_.reset();
        drawn_ = 0;
        draw(std::min(held, chunksForBudget()));
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        drags_.slowestSeconds = std::max(drags_.slowestSeconds, seconds);
        drags_.totalSeconds += seconds;
        const uint64_t heldSamples = chunks_.samples(held);
        if (drags_.frames++ == 0 || image_.total() < drags_.fewestSamples) {
            drags_.fewestSamples = image_.total();
            drags_.heldAtFewest = heldSamples;
        }
        return true;
    }
    if (drawn_ >= held) return false;
    // The next slice: as many samples again as the budget allows.
    const uint64_t target = image_.total() + (rate_ ? uint64_t(*rate_ * budget_) : 0);
    draw(std::max(drawn_ + 1, std::min(held, chunks_.chunksNear(target))));
    return true;
}

}  // namespace mcvr::client
