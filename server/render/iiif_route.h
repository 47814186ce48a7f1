#pragma once
// The IIIF Image API 3.0 routes (iiif_request.h has the mapping):
//   GET /iiif/3/{volume},{azimuth},{elevation}/info.json
//   GET /iiif/3/{volume},{azimuth},{elevation}/{region}/{size}/{rotation}/{quality}.{format}
//   GET /iiif/3/{volume},{azimuth},{elevation}   (303 to its info.json)
// Images come from the same RenderService as the render route: ETag, image
// cache, queue, deadline and tokens alike. Every answer carries the CORS
// headers of image_cross_origin.h, `*` for unguarded volumes by default.

#include "server/catalogue/volume_access.h"
#include "server/net/http_context.h"
#include "server/net/router.h"
#include "server/render/render_service.h"

namespace mcvr::server {

void addIiifRoutes(Router& router, const VolumeAccess& access, RenderService& renders,
                   const HttpContext& http);

}  // namespace mcvr::server
