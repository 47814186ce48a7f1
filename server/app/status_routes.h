#pragma once
// The server's own routes, open to every request:
//   GET /healthz   {"status": "ok"} while the server answers
//   GET /metrics   every room's counters (Prometheus text format 0.0.4)

#include "server/app/server_metrics.h"
#include "server/net/router.h"

namespace mcvr::server {

void addStatusRoutes(Router& router, const ServerMetrics& metrics);

}  // namespace mcvr::server
