#pragma once
// GET /api/v1/volumes/{name}/render?width=&height=&azimuth=&elevation=&zoom=
//     &perspective=&distance=&mode=&samples=&method=&brightness=&format=
// The server-side image of a volume (server/README.md documents every
// parameter, header and error).

#include "server/http/render_service.h"
#include "server/http/router.h"
#include "server/http/server_context.h"

namespace mcvr::http {

void addRenderRoutes(Router& router, ServerContext& context, RenderService& renders);

}  // namespace mcvr::http
