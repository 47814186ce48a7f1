#pragma once
// An image request as the render room draws it: the query protocol/ parsed
// and checked (ImageQuery), with what the server makes of it: the weights
// of shaded and depth images, the display brightness, the cloud the image
// is drawn from and the canonical form. Equal canonical strings mean equal
// images of a cloud, so the string (with the cloud's hash) names the image
// in the ETag and in the image cache.

#include <cstdint>
#include <optional>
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
    /// mapping asked for; residual as asked, else for X-ray images the
    /// server's default (limits.residual), else plain.
    protocol::CloudParams cloud(const RenderLimits& limits) const;
    /// The samples the image takes from `cloud`, known before the cloud's
    /// header is: the count asked for, or Eq. 17, within the cloud; none for
    /// `samples=auto` of a residual (or auto) cloud, which takes
    /// samplesFor(header).
    std::optional<uint64_t> knownSamples(const protocol::CloudParams& cloud) const;
    /// The samples the image takes from the cloud `header` describes: the
    /// count asked for, or one gray level by Eq. 17 (by its residual
    /// analogue, (D/F)^2 of it, for a residual cloud, and at least into the
    /// first chunk of each sign, without which the image is biased), at most
    /// the cloud's.
    uint64_t samplesFor(const CloudHeader& header) const;
    /// Every parameter, normalized, with the samples actually used
    /// ("auto" when they are not known yet: knownSamples()).
    std::string canonical(std::optional<uint64_t> samplesUsed) const;
};

/// Every cloud an image may be drawn from (each method: plain, residual of
/// each factor and auto, and with normals): the server's own, which no
/// request is refused for building.
std::vector<protocol::CloudParams> imageClouds(const RenderLimits& limits);

/// What the server's limits let an image request ask for.
protocol::ImageCaps imageCaps(const RenderLimits& limits);

/// The render route's query (protocol::parseImageQuery under `limits`).
/// Throws ParameterError for a residual cloud asked for an image other
/// than X-ray.
RenderParams parseRenderParams(const protocol::Query& query, const std::string& accept,
                               const RenderLimits& limits,
                               const protocol::TransferLookup& lookup = {});

}  // namespace mcvr::server
