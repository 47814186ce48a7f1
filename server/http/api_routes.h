#pragma once
// The server's HTTP API, as routes on a Router (server/README.md lists
// them with their parameters and status codes):
//   GET /healthz
//   GET /api/v1/volumes
//   GET /api/v1/volumes/{name}
//   GET /api/v1/volumes/{name}/cloud?samples=&method=&kernel=&seed=&build=
//   GET /api/v1/volumes/{name}/stream   (WebSocket; 501 until the stream exists)
//   GET /api/v1/clouds/{hash}
//   GET /metrics

#include "server/http/router.h"
#include "server/http/server_context.h"

namespace mcvr::http {

void addApiRoutes(Router& router, ServerContext& context);

}  // namespace mcvr::http
