#pragma once
// GET /api/v1/volumes/{name}/render?width=&height=&azimuth=&elevation=&zoom=
//     &perspective=&distance=&mode=&samples=&method=&brightness=&format=
// The server-side image of a volume (server/README.md documents every
// parameter, header and error).

#include "server/catalogue/volume_access.h"
#include "server/net/http_context.h"
#include "server/net/router.h"
#include "server/render/render_service.h"

namespace mcvr::server {

/// The render WebSocket (/render/ws) closes a peer silent for `socketIdleTimeout`.
void addRenderRoutes(Router& router, const VolumeAccess& access, HttpContext& http,
                     RenderService& renders, std::chrono::milliseconds socketIdleTimeout);

}  // namespace mcvr::server
