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
//
// A residual cloud's image starts as the exact projection of its coarse
// grid (made here, as `render` makes it), to which the signed samples add
// the residual's estimate (residual_film.h): its image of no samples is the
// coarse one, its error that of the residual.

#include <cstdint>
#include <memory>
#include <optional>

#include "core/render/camera.h"
#include "core/render/film.h"
#include "core/render/residual_film.h"
#include "server/render/image_cache.h"
#include "server/render/loaded_clouds.h"
#include "server/render/render_params.h"

namespace mcvr::server {

class ProgressiveImage {
  public:
    /// An empty image of `params` drawn from `cloud`, which must hold
    /// normals for a shaded image and be plain for any mode but X-ray (an
    /// ArgumentError otherwise).
    ProgressiveImage(std::shared_ptr<const LoadedCloud> cloud, const RenderParams& params);

    /// Samples in the image so far (the prefix length).
    uint64_t samples() const;
    /// The samples the params ask of this cloud (RenderParams::samplesFor).
    uint64_t budget() const { return params_.samplesFor(cloud_->cloud.header()); }
    /// Whether advancing in several steps gives the image of one step, bit
    /// for bit (X-ray counts, plain or residual).
    bool splitInvariant() const { return !film_ || film_->splitInvariant(); }
    /// Adds the cloud's samples from samples() up to `end` (at most the
    /// cloud's count) in one film add.
    void advance(uint64_t end);
    /// The current image encoded in the params' format, with its samples and
    /// estimated RMS error in gray levels.
    RenderedImage encode() const;

  private:
    std::shared_ptr<const LoadedCloud> cloud_;
    RenderParams params_;
    Camera camera_;
    std::optional<Film> film_;              ///< a plain cloud's
    std::optional<ResidualFilm> residual_;  ///< a residual cloud's
};

}  // namespace mcvr::server
