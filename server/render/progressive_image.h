#pragma once
// The image of one RenderParams as it refines: a prefix of a cloud grows
// sample block by sample block into one film, and the current state is
// encoded whenever a frame is wanted. The render route makes its images
// with it in one go, the progressive streams frame by frame, so an image of
// N samples is the same in both.
//
// X-ray counts are exact integers: any split of the prefix gives the
// offline render's pixels. Shaded and depth images sum floats, whose last
// bits depend on the split; only an image made by a single advance() (as
// the render route makes it) is bit-equal to the offline one (film.h).

#include <cstdint>
#include <memory>

#include "core/cloud/point_cloud.h"
#include "core/render/camera.h"
#include "core/render/film.h"
#include "server/render/image_cache.h"
#include "server/render/render_params.h"

namespace mcvr::server {

class ProgressiveImage {
  public:
    /// An empty image of `params` drawn from `cloud`, which must hold
    /// normals for a shaded image (an ArgumentError otherwise).
    ProgressiveImage(std::shared_ptr<const PointCloud> cloud, const RenderParams& params);

    /// Samples in the image so far (the prefix length).
    uint64_t samples() const { return film_.samples(); }
    /// Whether advancing in several steps gives the image of one step, bit
    /// for bit (X-ray counts).
    bool splitInvariant() const { return film_.splitInvariant(); }
    /// Adds the cloud's samples from samples() up to `end` (at most the
    /// cloud's count) in one film add.
    void advance(uint64_t end);
    /// The current image encoded in the params' format, with its samples and
    /// estimated RMS error in gray levels.
    RenderedImage encode() const;

  private:
    std::shared_ptr<const PointCloud> cloud_;
    RenderParams params_;
    Camera camera_;
    Film film_;
};

}  // namespace mcvr::server
