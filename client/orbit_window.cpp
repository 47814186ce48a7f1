#include "client/orbit_window.h"

#include <atomic>
#include <cstdio>
#include <exception>
#include <thread>

#include "core/util/parse.h"

namespace mcvr::client {

OrbitWindow::OrbitWindow(ImageWindow& window, const ReceivedChunks& chunks,
                         const ViewSettings& settings, double frameBudgetSeconds,
                         std::string volume)
    : window_(window),
      chunks_(chunks),
      settings_(settings),
      budget_(frameBudgetSeconds),
      volume_(std::move(volume)) {}

SessionResult OrbitWindow::stream(ViewSession& session) {
    std::atomic<bool> done = false;
    std::exception_ptr failure;
    SessionResult result;
    std::thread worker([&] {
        try {
            result = session.run();
        } catch (...) {
            failure = std::current_exception();
        }
        done = true;
    });
    // Waits of 10 ms at most between frames: a new chunk or the end of the
    // stream shows within that, and an idle window costs nothing.
    while (!done) {
        if (window_.closed())
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        else
            step(0.01);
    }
    worker.join();
    if (failure) std::rethrow_exception(failure);
    return result;
}

void OrbitWindow::step(double waitSeconds) {
    window_.waitEvents(waitSeconds);
    if (!haveCloud()) return;
    const PointerDrag d = window_.takeDrag();
    const auto now = std::chrono::steady_clock::now();
    const bool moved = d.dx != 0 || d.dy != 0;
    if (moved) lastMotion_ = now;
    orbit_->drag(d.dx, d.dy);
    // While the button is held the next drag is due any moment: draw what
    // it moved, and refine once it is released or the pointer has rested.
    if (!moved && d.held && now - lastMotion_ < kRest) return;
    if (orbit_->update()) show();
}

void OrbitWindow::show() {
    char title[200];
    if (orbit_->showsPreview())
        std::snprintf(title, sizeof title,
                      "mcvr-client  %s  preview (blurred, before the coarse grid)  azimuth %.1f  "
                      "elevation %.1f",
                      volume_.c_str(), orbit_->view().azimuthDeg, orbit_->view().elevationDeg);
    else
        std::snprintf(title, sizeof title,
                      "mcvr-client  %s  %s samples  %.2f gray RMS  azimuth %.1f  elevation %.1f",
                      volume_.c_str(), formatCount(orbit_->samples()).c_str(),
                      orbit_->estimatedRmsGray(), orbit_->view().azimuthDeg,
                      orbit_->view().elevationDeg);
    window_.show(orbit_->pixels(), orbit_->channels(), title);
}

// The view is made once the stream has named its cloud (and, for a
// residual cloud, sent its coarse grid or the grid's preview).
bool OrbitWindow::haveCloud() {
    if (orbit_) return true;
    const auto cloud = chunks_.cloud();
    if (!cloud || (cloud->residual && !chunks_.coarse() && !chunks_.preview())) return false;
    orbit_.emplace(*cloud, chunks_, settings_, budget_);
    // A residual cloud's first image (its preview or coarse projection)
    // comes before any chunk: shown now, not at the first chunk.
    show();
    return true;
}

void OrbitWindow::complete(OnePassImage onePass) {
    if (!haveCloud()) return;
    orbit_->setOnePass(std::move(onePass));
    while (orbit_->update()) {
    }
    show();
}

void OrbitWindow::untilClosed() {
    while (!window_.closed()) step(0.05);
}

ViewParams OrbitWindow::view() const {
    return orbit_ ? orbit_->view() : settings_.view;
}

uint64_t OrbitWindow::samples() const {
    return orbit_ ? orbit_->samples() : 0;
}

DragRecord OrbitWindow::drags() const {
    return orbit_ ? orbit_->drags() : DragRecord{};
}

}  // namespace mcvr::client
