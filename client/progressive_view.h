#pragma once
// What the client makes of the samples it receives: the image of its view,
// added to chunk by chunk exactly as the offline renderer adds a cloud,
// frames written at each doubling of the sample count, the final images,
// and the estimated error that tells when the image needs no more.
//
// X-ray images are integer counts (Accumulator), so adding chunk by chunk
// gives the offline image exactly. Shaded and depth-cued images sum float
// weights, whose last bits depend on how the samples are split; the view
// therefore keeps the prefix it received (as readCloud would load it) and
// renders every written image in one pass over it, as `render` does, while
// a running WeightedAccumulator serves the error estimate.

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/render/progressive_frames.h"
#include "core/render/weighted_accumulator.h"
#include "core/shading/render_mode.h"
#include "core/shading/shading_scene.h"
#include "core/shading/shading_table.h"

namespace mcvr::client {

struct ViewSettings {
    ImageSize size{512, 512};
    ViewParams view;
    double brightness = 1.0 / 16.0;
    RenderMode mode = RenderMode::XRay;
    ShadingScene scene;  ///< lights and depth cue of shaded and depth-cued images
    std::filesystem::path outDir = "view";
};

class ProgressiveView {
  public:
    explicit ProgressiveView(const ViewSettings& settings);
    ~ProgressiveView();

    const ViewSettings& settings() const { return settings_; }
    /// Sets up the camera for the cloud's volume. A resumed stream passes
    /// the same cloud again; another cloud is an ArgumentError (its samples
    /// cannot be mixed with those already held), and so is a cloud without
    /// normals for a shaded view.
    void setCloud(const CloudHeader& header);
    const std::optional<CloudHeader>& cloud() const { return cloud_; }

    /// Adds decoded chunks firstChunk, firstChunk + 1, ... of the cloud
    /// given to setCloud, then writes a frame if a doubling of the sample
    /// count was crossed.
    void add(std::vector<DecodedChunk>& chunks, uint64_t firstChunk);

    /// The X-ray counts (empty in the other modes).
    const Accumulator& accumulator() const { return acc_; }
    /// Shaded and depth-cued views: the image of every sample held, in one
    /// pass, equal to `render --mode ... --prefix samples()`.
    WeightedAccumulator weightedImage() const;
    /// The same at another view (a window's turned one).
    WeightedAccumulator weightedImage(const ViewParams& view) const;
    uint64_t samples() const;
    double estimatedRmsGray() const;
    int channels() const { return renderModeChannels(settings_.mode); }

    /// DIR/final.png (Eq. 15) and DIR/final.exr (I, one float channel; three
    /// for shaded views).
    void writeFinal() const;

  private:
    bool weighted() const { return settings_.mode != RenderMode::XRay; }
    SampleWeighting weighting() const;
    WeightedAccumulator finalWeighted() const;

    ViewSettings settings_;
    Accumulator acc_;
    ProgressiveFrames frames_;
    std::optional<CloudHeader> cloud_;
    std::unique_ptr<Camera> camera_;
    // Shaded and depth-cued views only.
    std::optional<WeightedAccumulator> running_;
    std::optional<PointCloud> held_;
    std::unique_ptr<ShadingTable> table_;
    std::optional<size_t> normalIndex_;
};

}  // namespace mcvr::client
