#include "client/orbit_view.h"

#include <algorithm>
#include <chrono>

#include "core/render/coarse_projection.h"
#include "core/util/error.h"

namespace mcvr::client {

OrbitView::OrbitView(const CloudHeader& cloud, const ReceivedChunks& chunks,
                     const ViewSettings& settings, double frameBudgetSeconds)
    : cloud_(cloud),
      chunks_(chunks),
      settings_(settings),
      budget_(frameBudgetSeconds),
      film_(cloud, settings.film(), kViewNormalsRemedy) {
    if (!cloud.residual) return;
    coarse_ = chunks.coarse();
    if (!coarse_) preview_ = chunks.preview();
    if (!coarse_ && !preview_)
        throw ArgumentError("residual cloud " + cloud.contentHash() +
                            ": neither its coarse grid nor its preview has come yet");
    startResidual();
}

// The exact coarse image of the current view (or, until the grid is in,
// the preview's), with no samples on it yet.
void OrbitView::startResidual() {
    const Camera camera(cloud_.volume, settings_.view, settings_.size);
    residual_.emplace(cloud_, settings_.film(),
                      coarse_ ? coarseProjection(*coarse_, cloud_, camera)
                              : coarsePreviewProjection(*preview_, cloud_, camera));
}

OrbitView::~OrbitView() = default;

void OrbitView::drag(double dx, double dy) {
    if (dx == 0 && dy == 0) return;
    ViewParams& v = settings_.view;
    v.azimuthDeg += kDegreesPerPixel * dx;
    v.elevationDeg = std::clamp(v.elevationDeg + kDegreesPerPixel * dy, -90.0, 90.0);
    moved_ = true;
}

// X-ray counts are the same however they were drawn: no image replaces them.
void OrbitView::setOnePass(OnePassImage onePass) {
    if (!film_.splitInvariant()) onePass_ = std::move(onePass);
}

double OrbitView::estimatedRmsGray() const {
    if (samples() == 0) return 0.0;
    return residual_ ? residual_->estimatedRmsGray() : film_.estimatedRmsGray();
}

const Accumulator& OrbitView::image() const {
    if (residual_)
        throw ArgumentError(
            "a residual view's image is its coarse image plus signed counts; it "
            "has no X-ray counts of its own");
    if (!film_.counts())
        throw ArgumentError("a " + renderModeName(settings_.mode) +
                            " view sums weights; it has no X-ray counts");
    return *film_.counts();
}

// Chunks whose samples the last frames' rate draws within the budget; one
// chunk before any frame was timed.
size_t OrbitView::chunksForBudget() const {
    if (!rate_) return 1;
    return chunks_.chunksNear(uint64_t(*rate_ * budget_));
}

void OrbitView::reset() {
    film_.reset();
    if (residual_) startResidual();
    drawn_ = 0;
    onePassShown_ = false;
}

void OrbitView::draw(size_t end) {
    const auto start = std::chrono::steady_clock::now();
    const uint64_t before = samples();
    const Camera camera(cloud_.volume, settings_.view, settings_.size);
    const std::vector<ChunkBytes> chunks = chunks_.range(drawn_, end);
    residual_ ? residual_->addChunks(chunks, camera) : film_.addChunks(chunks, camera);
    drawn_ = end;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Frames of a few microseconds time the clock, not the drawing.
    if (seconds < 2e-5) return;
    const double rate = double(samples() - before) / seconds;
    rate_ = rate_ ? 0.5 * (*rate_ + rate) : rate;
}

bool OrbitView::update() {
    if (showsPreview() && (coarse_ = chunks_.coarse())) {
        preview_.reset();
        reset();
        return true;
    }
    const size_t held = chunks_.count();
    if (moved_) {
        moved_ = false;
        const auto start = std::chrono::steady_clock::now();
        reset();
        draw(std::min(held, chunksForBudget()));
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        drags_.slowestSeconds = std::max(drags_.slowestSeconds, seconds);
        drags_.totalSeconds += seconds;
        const uint64_t heldSamples = chunks_.samples(held);
        if (drags_.frames++ == 0 || samples() < drags_.fewestSamples) {
            drags_.fewestSamples = samples();
            drags_.heldAtFewest = heldSamples;
        }
        return true;
    }
    if (drawn_ >= held) {
        if (!onePass_ || onePassShown_) return false;
        // The one-pass image holds every chunk received, as the image does now.
        film_ = Film(cloud_, settings_.film(), onePass_(settings_.view));
        onePassShown_ = true;
        return true;
    }
    // The next slice: as many samples again as the budget allows.
    const uint64_t target = samples() + (rate_ ? uint64_t(*rate_ * budget_) : 0);
    draw(std::max(drawn_ + 1, std::min(held, chunks_.chunksNear(target))));
    return true;
}

}  // namespace mcvr::client
