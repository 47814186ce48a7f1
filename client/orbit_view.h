#pragma once
// The image a window shows of the samples received, at a view the user
// turns by dragging (the paper's Sec. 3): while the view moves, each frame
// draws the whole-chunk prefix that the last frames' drawing rate says fits
// the frame budget, so the frame rate stays interactive; once the view is
// still, the rest of the samples held, and those still arriving, are added
// in budget-sized slices, so the window answers between slices. Every image
// is of a whole-chunk prefix and unbiased, drawn by Film::addChunks. X-ray
// counts equal `render --prefix` of it at the same view, count for count.
// Shaded and depth-cued images sum float weights chunk by chunk, whose last
// bits depend on how the samples were split, so once the stream has ended
// and the still image holds every sample, it is replaced by the one-pass
// image (weighted_image.h), which equals `render --mode M --prefix N` bit
// for bit. A residual cloud's view starts from the exact coarse image of
// the view it is turned to (coarse_projection.h, from the coarse grid the
// chunks came with) and adds the signed chunks to it, as the stream's view
// does (residual_film.h); until the grid is in, it shows (and turns) the
// projection of the grid's preview, blurred and without samples.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "client/progressive_view.h"
#include "client/received_chunks.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/render/film.h"
#include "core/render/residual_film.h"
#include "core/render/weighted_accumulator.h"

namespace mcvr::client {

/// What the drags drew, for the session record.
struct DragRecord {
    uint64_t frames = 0;          ///< frames drawn while the view moved
    uint64_t fewestSamples = 0;   ///< the smallest prefix such a frame drew
    uint64_t heldAtFewest = 0;    ///< the samples held when it was drawn
    double slowestSeconds = 0.0;  ///< the longest such a frame took to draw
    double totalSeconds = 0.0;    ///< all of them together
};

/// The one-pass weighted image of every sample held, at a view.
using OnePassImage = std::function<WeightedAccumulator(const ViewParams&)>;

class OrbitView {
  public:
    /// Azimuth and elevation change by this many degrees per pixel of drag
    /// (right: azimuth up; down: elevation up), as in the web viewer.
    static constexpr double kDegreesPerPixel = 0.5;

    /// A view of `settings` (size, starting view, brightness, mode, scene).
    /// Throws ArgumentError for a shaded view of a cloud without normals,
    /// and for a residual cloud of which `chunks` holds neither the coarse
    /// grid nor its preview yet.
    OrbitView(const CloudHeader& cloud, const ReceivedChunks& chunks, const ViewSettings& settings,
              double frameBudgetSeconds);
    ~OrbitView();

    /// Turns the view by a drag of (dx, dy) pixels; elevation stays in [-90, 90].
    void drag(double dx, double dy);
    /// Draws the next frame: the coarse image once a residual cloud's grid
    /// has come after its preview, a budget-sized prefix after a drag, else
    /// the next slice of the samples held, else (shaded and depth-cued
    /// views, once setOnePass was called) the one-pass image. Returns false
    /// when there was nothing to draw.
    bool update();
    /// For shaded and depth-cued views, once no more chunks will arrive:
    /// where the still image that holds every chunk comes from.
    void setOnePass(OnePassImage onePass);

    /// Samples in the image (M), including those outside it.
    uint64_t samples() const { return residual_ ? residual_->samples() : film_.samples(); }
    /// Eq. 15 of the image at the settings' brightness, W*H*channels() bytes.
    std::vector<uint8_t> pixels() const { return residual_ ? residual_->pixels() : film_.pixels(); }
    int channels() const { return film_.channels(); }
    /// The image's own estimate of its RMS error in gray levels (0 while empty).
    double estimatedRmsGray() const;
    /// The X-ray counts; an ArgumentError in the other modes and for a
    /// residual cloud.
    const Accumulator& image() const;
    /// A residual cloud's image (coarse plus signed counts), else null.
    const ResidualFilm* residualImage() const { return residual_ ? &*residual_ : nullptr; }
    /// The weighted sums of shaded and depth-cued views (null for X-ray).
    const WeightedAccumulator* weightedImage() const { return film_.weights(); }
    const ViewParams& view() const { return settings_.view; }
    const DragRecord& drags() const { return drags_; }
    /// Whether the image is a residual cloud's preview (its grid not in yet).
    bool showsPreview() const { return residual_ && !coarse_; }

  private:
    size_t chunksForBudget() const;
    void reset();
    void draw(size_t end);
    void startResidual();

    CloudHeader cloud_;
    const ReceivedChunks& chunks_;
    ViewSettings settings_;
    double budget_;
    Film film_;
    std::optional<CoarseGrid> coarse_;      ///< residual clouds only
    std::optional<CoarseGrid> preview_;     ///< until coarse_ comes
    std::optional<ResidualFilm> residual_;  ///< residual clouds: the image instead of film_
    OnePassImage onePass_;                  ///< shaded and depth-cued views only
    bool onePassShown_ = false;

    size_t drawn_ = 0;  ///< chunks in the image
    bool moved_ = false;
    std::optional<double> rate_;  ///< samples drawn a second, a running average
    DragRecord drags_;
};

}  // namespace mcvr::client
