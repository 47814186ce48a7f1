#pragma once
// What an image request asks for (GET /api/v1/volumes/{name}/render and
// the IIIF routes), checked against the server's limits and put in a
// canonical form: equal canonical strings mean equal images of a cloud, so
// the string (with the cloud's hash) names the image in the ETag and in
// the image cache.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "core/render/camera.h"
#include "core/render/image_format.h"
#include "core/shading/render_mode.h"
#include "core/shading/shading_scene.h"
#include "server/cache/cloud_params.h"
#include "server/render/render_limits.h"

namespace mcvr::server {

struct RenderParams {
    ImageSize size{512, 512};  ///< as `render --size`
    ViewParams view;           ///< azimuth, elevation, zoom, perspective, distance
    RenderMode mode = RenderMode::XRay;
    std::optional<uint64_t> samples;  ///< none: "auto", Eq. 17
    SamplingMethod method = SamplingMethod::MonteCarlo;
    std::optional<double> brightness;  ///< none: the mode's default, as `render` has it
    ImageFormat format = ImageFormat::Png;

    /// The weights of shaded and depth images with `render`'s defaults: the
    /// default lights for shaded, the linear cue for depth.
    ShadingScene scene() const;
    /// B of Eq. 15: the given one, else 1/16 over the mode's mean weight,
    /// which is 1 for X-ray (core/shading/display_brightness.h).
    double displayBrightness() const;
    /// Samples asked for: the count, or for "auto" Eq. 17 at this size and
    /// the given brightness (1/16 when none is given, as `render --samples
    /// auto` computes it in every mode).
    uint64_t samplesWanted() const;
    /// The cloud the image is drawn from: `limits.cloudSamples` samples of
    /// the method, with normals for shaded images.
    CloudParams cloud(const RenderLimits& limits) const;
    /// Every parameter, normalized, with the samples actually used.
    std::string canonical(uint64_t samplesUsed) const;
};

/// The render route's query: width, height, azimuth, elevation, zoom,
/// perspective, distance, mode, samples, method, brightness, format. The
/// format, when absent, follows `accept` (the Accept header; PNG when it
/// allows anything or is empty). Throws HttpError 400 "bad_parameter"
/// naming the parameter for an unknown parameter, a malformed value, an
/// image over limits.maxPixels or samples over limits.cloudSamples, and
/// 406 "not_acceptable" for an Accept header no format satisfies.
RenderParams parseRenderParams(const std::map<std::string, std::string>& query,
                               const std::string& accept, const RenderLimits& limits);

/// Checks size, samples and brightness against `limits`; throws as
/// parseRenderParams does. For requests built by other routes (IIIF).
void checkRenderLimits(const RenderParams& params, const RenderLimits& limits);

/// The format an Accept header prefers among png, jpeg and exr (highest q,
/// then the order given); none when it accepts none of them.
std::optional<ImageFormat> formatForAccept(const std::string& accept);

}  // namespace mcvr::server
