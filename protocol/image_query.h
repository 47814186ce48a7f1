#pragma once
// What an image request asks for: the query of GET /api/v1/volumes/{name}/
// render and /render/stream, a view of the render WebSocket, and what the
// IIIF routes map their path onto. Parsed, checked against the server's
// caps and put in plain values; the server's render room gives them their
// meaning (server/render/render_params.h).

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "core/cloud/cloud_header.h"
#include "core/image/image_format.h"
#include "core/render/view.h"
#include "core/shading/render_mode.h"
#include "protocol/density_query.h"

namespace mcvr::protocol {

using Query = std::map<std::string, std::string>;

struct ImageQuery {
    ImageSize size{512, 512};  ///< as `render --size`
    ViewParams view;           ///< azimuth, elevation, zoom, perspective, distance
    RenderMode mode = RenderMode::XRay;
    std::optional<uint64_t> samples;  ///< none: "auto", Eq. 17
    SamplingMethod method = SamplingMethod::MonteCarlo;
    std::optional<double> brightness;  ///< none: the mode's default, as `render` has it
    ImageFormat format = ImageFormat::Png;
    /// How the volume's values become densities for the cloud the image is
    /// drawn from; the identity by default.
    DensityMapping density = {};
    /// The cloud the image is drawn from: 0 the plain one, K = 2, 4, 8 the
    /// residual cloud of that coarse factor, CloudParams::kAutoResidual
    /// whichever of them the server measures to be cheaper; none for the
    /// server's default.
    std::optional<int> residual;

    /// Samples asked for: the count, or for "auto" Eq. 17 at this size and
    /// the given brightness (1/16 when none is given, as `render --samples
    /// auto` computes it in every mode).
    uint64_t samplesWanted() const;
};

/// What a server lets an image request ask for.
struct ImageCaps {
    int64_t maxPixels = int64_t(4) << 20;  ///< width * height of one image
    /// The samples of the cloud images are drawn from: the most one image may use.
    uint64_t cloudSamples = kDefaultCloudSamples;
    int iiifSize = 1024;  ///< width and height of an IIIF view's full image
};

/// The query's width, height, azimuth, elevation, zoom, perspective,
/// distance, mode, samples, method, brightness, format, residual (0, 2, 4,
/// 8 or auto, as the cloud query spells it, 0 for the plain cloud) and the density
/// parameters (protocol/density_query.h, `tf` read through `lookup`). The format, when
/// absent, follows `accept` (the Accept header; PNG when it allows anything
/// or is empty). Throws ParameterError naming the parameter for an unknown
/// parameter, a malformed value, an image over caps.maxPixels or samples over
/// caps.cloudSamples, and ApiFailure "not_acceptable" for an Accept header
/// no format satisfies.
ImageQuery parseImageQuery(const Query& query, const std::string& accept, const ImageCaps& caps,
                           const TransferLookup& lookup = {});

/// Checks size and samples against `caps`; throws as parseImageQuery does.
/// For requests built by other routes (IIIF).
void checkImageCaps(const ImageQuery& query, const ImageCaps& caps);

/// The format an Accept header prefers among png, jpeg and exr (highest q,
/// then the order given); none when it accepts none of them.
std::optional<ImageFormat> formatForAccept(const std::string& accept);

}  // namespace mcvr::protocol
