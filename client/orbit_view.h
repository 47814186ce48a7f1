#pragma once
// The image a window shows of the samples received, at a view the user
// turns by dragging (the paper's Sec. 3): while the view moves, each frame
// draws the whole-chunk prefix that the last frames' drawing rate says fits
// the frame budget, so the frame rate stays interactive; once the view is
// still, the rest of the samples held, and those still arriving, are added
// in budget-sized slices, so the window answers between slices. Every image
// is of a whole-chunk prefix, unbiased, and equal count for count to
// `render --prefix` of it at the same view (Accumulator::addChunks).

#include <cstdint>
#include <optional>

#include "client/received_chunks.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"

namespace mcvr::client {

/// What the drags drew, for the session record.
struct DragRecord {
    uint64_t frames = 0;          ///< frames drawn while the view moved
    uint64_t fewestSamples = 0;   ///< the smallest prefix such a frame drew
    uint64_t heldAtFewest = 0;    ///< the samples held when it was drawn
    double slowestSeconds = 0.0;  ///< the longest such a frame took to draw
    double totalSeconds = 0.0;    ///< all of them together
};

class OrbitView {
  public:
    /// Azimuth and elevation change by this many degrees per pixel of drag
    /// (right: azimuth up; down: elevation up), as in the web viewer.
    static constexpr double kDegreesPerPixel = 0.5;

    OrbitView(const CloudHeader& cloud, const ReceivedChunks& chunks, ViewParams view,
              ImageSize size, double frameBudgetSeconds);

    /// Turns the view by a drag of (dx, dy) pixels; elevation stays in [-90, 90].
    void drag(double dx, double dy);
    /// Draws the next frame: a budget-sized prefix after a drag, else the
    /// next slice of the samples held. Returns false when there was nothing
    /// to draw (the image holds every chunk received at this view).
    bool update();

    const Accumulator& image() const { return image_; }
    const ViewParams& view() const { return view_; }
    const DragRecord& drags() const { return drags_; }

  private:
    size_t chunksForBudget() const;
    void draw(size_t end);

    CloudHeader cloud_;
    const ReceivedChunks& chunks_;
    ChunkDecoder decoder_;
    ViewParams view_;
    ImageSize size_;
    double budget_;
    Accumulator image_;
    size_t drawn_ = 0;  ///< chunks in image_
    bool moved_ = false;
    std::optional<double> rate_;  ///< samples drawn a second, a running average
    DragRecord drags_;
};

}  // namespace mcvr::client
