#pragma once
// An image request as the render room draws it: the query protocol/ parsed
// and checked (ImageQuery), with what the server makes of it: the weights
// of shaded and depth images, the display brightness, the cloud the image
// is drawn from and the canonical form. Equal canonical strings mean equal
// images of a cloud, so the string (with the cloud's hash) names the image
// in the ETag and in the image cache.

#include <cstdint>
#include <string>

#include "core/shading/shading_scene.h"
#include "protocol/cloud_params.h"
#include "protocol/image_query.h"
#include "server/render/render_limits.h"

namespace mcvr::server {

struct RenderParams : protocol::ImageQuery {
    /// The weights of shaded and depth images with `render`'s defaults: the
    /// default lights for shaded, the linear cue for depth.
    ShadingScene scene() const;
    /// B of Eq. 15: the given one, else 1/16 over the mode's mean weight,
    /// which is 1 for X-ray (core/shading/display_brightness.h).
    double displayBrightness() const;
    /// The cloud the image is drawn from: `limits.cloudSamples` samples of
    /// the method, with normals for shaded images, through the density
    /// mapping asked for.
    protocol::CloudParams cloud(const RenderLimits& limits) const;
    /// Every parameter, normalized, with the samples actually used.
    std::string canonical(uint64_t samplesUsed) const;
};

/// What the server's limits let an image request ask for.
protocol::ImageCaps imageCaps(const RenderLimits& limits);

/// The render route's query (protocol::parseImageQuery under `limits`).
RenderParams parseRenderParams(const protocol::Query& query, const std::string& accept,
                               const RenderLimits& limits,
                               const protocol::TransferLookup& lookup = {});

}  // namespace mcvr::server
