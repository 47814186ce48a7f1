#pragma once
// What the client makes of the samples it receives: the image of its view,
// added to chunk by chunk exactly as the offline renderer adds a cloud,
// frames written at each doubling of the sample count, the final images,
// and the estimated error that tells when the image needs no more.
//
// X-ray images are integer counts, so the film added to chunk by chunk is
// the offline image exactly. Shaded and depth-cued images sum float
// weights, whose last bits depend on how the samples are split; the view
// therefore keeps the prefix it received (as readCloud would load it) and
// renders every written image in one pass over it, as `render` does, while
// the running film serves the error estimate (film.h).
//
// A residual cloud's view (X-ray only) waits for the coarse grid: its first
// frame is the exact coarse image, noise-free and blurred (after the image
// of the grid's preview, when the stream sends one), and every chunk
// after it adds the signed residual estimate to the film of its sign
// (residual_film.h), so the image refines from there.

#include <filesystem>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/image/progressive_frames.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/render/film.h"
#include "core/render/residual_film.h"
#include "core/render/weighted_accumulator.h"
#include "core/sampling/coarse_grid.h"
#include "core/shading/render_mode.h"
#include "core/shading/shading_scene.h"

namespace mcvr::client {

/// Where a view tells the user to find the normals a shaded image needs.
inline constexpr std::string_view kViewNormalsRemedy = "ask the server for the cloud with normals";

struct ViewSettings {
    ImageSize size{512, 512};
    ViewParams view;
    double brightness = 1.0 / 16.0;
    RenderMode mode = RenderMode::XRay;
    ShadingScene scene;  ///< lights and depth cue of shaded and depth-cued images
    std::filesystem::path outDir = "view";

    /// The film of these settings: size, mode, scene and brightness.
    FilmSettings film() const { return {size, mode, scene, brightness}; }
};

class ProgressiveView {
  public:
    explicit ProgressiveView(const ViewSettings& settings);
    ~ProgressiveView();

    const ViewSettings& settings() const { return settings_; }
    /// Sets up the camera for the cloud's volume. A resumed stream passes
    /// the same cloud again; another cloud is an ArgumentError (its samples
    /// cannot be mixed with those already held), and so is a cloud without
    /// normals for a shaded view, and a residual cloud for any view but
    /// X-ray.
    void setCloud(const CloudHeader& header);
    const std::optional<CloudHeader>& cloud() const { return cloud_; }

    /// The coarse grid of the residual cloud given to setCloud: projects it
    /// at the view and writes the first frame, the coarse image. A resumed
    /// stream may send it again; the view keeps the one it has.
    void setCoarse(const CoarseGrid& grid);
    /// The preview of that grid (core/cloud/coarse_preview.h), which comes
    /// first: writes a frame of its projection, a blurred coarse image, unless
    /// the grid itself is in already.
    void setPreview(const CoarseGrid& preview);
    /// Whether the view's cloud is residual and its coarse grid in.
    bool hasCoarse() const { return residual_.has_value(); }
    /// The image of a residual cloud's view once its coarse grid is in, else null.
    const ResidualFilm* residualFilm() const { return residual_ ? &*residual_ : nullptr; }

    /// Adds decoded chunks firstChunk, firstChunk + 1, ... of the cloud
    /// given to setCloud, then writes a frame if a doubling of the sample
    /// count was crossed. Throws ArgumentError for the chunks of a residual
    /// cloud before its coarse grid.
    void add(std::vector<DecodedChunk>& chunks, uint64_t firstChunk);

    /// The X-ray counts; an ArgumentError in the other modes and for a
    /// residual cloud (whose image is the coarse one plus signed counts).
    const Accumulator& accumulator() const;
    /// Shaded and depth-cued views: the image of every sample held, in one
    /// pass, equal to `render --mode ... --prefix samples()`.
    WeightedAccumulator weightedImage() const;
    /// The same at another view (a window's turned one).
    WeightedAccumulator weightedImage(const ViewParams& view) const;
    uint64_t samples() const { return residual_ ? residual_->samples() : film_.samples(); }
    double estimatedRmsGray() const {
        return residual_ ? residual_->estimatedRmsGray() : film_.estimatedRmsGray();
    }
    int channels() const { return film_.channels(); }

    /// DIR/final.png (Eq. 15) and DIR/final.exr (I, one float channel; three
    /// for shaded views).
    void writeFinal() const;

  private:
    std::optional<Film> onePass(const ViewParams& view) const;
    void addResidual(const std::vector<DecodedChunk>& chunks, uint64_t firstChunk);

    ViewSettings settings_;
    ProgressiveFrames frames_;
    std::optional<CloudHeader> cloud_;
    std::unique_ptr<Camera> camera_;
    Film film_;  ///< every sample received, added chunk by chunk
    // Shaded and depth-cued views only: the prefix received, for the
    // one-pass images.
    std::optional<PointCloud> held_;
    std::optional<ResidualFilm> residual_;  ///< residual clouds, once the coarse grid is in
};

}  // namespace mcvr::client
