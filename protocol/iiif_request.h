#pragma once
// The IIIF Image API 3.0 path form, mapped onto the renderer:
//   /iiif/3/{volume},{azimuth},{elevation}/{region}/{size}/{rotation}/{quality}.{format}
// The identifier names a view; its full image is the orthographic view at
// zoom 1, F x F pixels (F = ImageCaps::iiifSize, the info.json size).
// A region is a window of that full image, and the image returned is not a
// crop of it but a render of just that window: with s = region width /
// output width (full pixels per output pixel), the camera has
//   zoom = F / (min(output width, output height) s)
//   pan  = ((cx - F/2) 2/F, (F/2 - cy) 2/F),  (cx, cy) = region corner + output size s / 2,
// so output pixel (u, v) covers the full image's [x + u s, x + (u+1) s) by
// [y + v s, y + (v+1) s): the samples that full-image area holds, at the
// output's resolution. It equals `mcvr-server render --size WxH --zoom Z
// --pan X,Y` of the same view.

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "protocol/image_query.h"

namespace mcvr::protocol {

/// "{volume},{azimuth},{elevation}".
struct IiifIdentifier {
    std::string volume;
    double azimuthDeg = 0.0;
    double elevationDeg = 0.0;
};
/// Throws ApiFailure "bad_identifier" for any other form.
IiifIdentifier parseIiifIdentifier(const std::string& id);

/// The render an image request asks for: quality default and gray are the
/// X-ray image, color the shaded one; format png or jpg; samples auto.
/// Throws ParameterError naming the region, size, rotation,
/// quality or format that is malformed or not supported (rotation other than
/// 0, upscaling without '^', a w,h that distorts the region, an image over
/// caps.maxPixels).
ImageQuery iiifImageQuery(const IiifIdentifier& id, const std::string& region,
                          const std::string& size, const std::string& rotation,
                          const std::string& qualityFormat, const ImageCaps& caps);

/// The info.json of the view whose service URI is `serviceId`.
nlohmann::json iiifInfo(const std::string& serviceId, const ImageCaps& caps);

}  // namespace mcvr::protocol
