#pragma once
// The IIIF Image API 3.0 routes (iiif_request.h has the mapping):
//   GET /iiif/3/{volume},{azimuth},{elevation}/info.json
//   GET /iiif/3/{volume},{azimuth},{elevation}/{region}/{size}/{rotation}/{quality}.{format}
//   GET /iiif/3/{volume},{azimuth},{elevation}   (303 to its info.json)
// Images come from the same RenderService as the render route: ETag, image
// cache, queue, deadline and tokens alike.

#include "server/http/render_service.h"
#include "server/http/router.h"
#include "server/http/server_context.h"

namespace mcvr::http {

void addIiifRoutes(Router& router, ServerContext& context, RenderService& renders);

}  // namespace mcvr::http
