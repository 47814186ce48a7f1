#include "server/app/status_routes.h"

#include <nlohmann/json.hpp>

#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

using beast_http::status;

Response health(const RouteRequest&) {
    return jsonResponse(status::ok, {{"status", "ok"}});
}

Response metricsText(const ServerMetrics& metrics) {
    StringResponse res{status::ok, 11};
    res.set(beast_http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
    res.set(beast_http::field::cache_control, "no-store");
    res.body() = metrics.text();
    res.prepare_payload();
    return res;
}

}  // namespace

void addStatusRoutes(Router& router, const ServerMetrics& metrics) {
    // Exempt from the per-client shares: a client that has used its shares
    // up (a proxy, a health checker beside heavy traffic) still gets these.
    router.get("/healthz", health, ShareRule::Exempt);
    router.get(
        "/metrics", [&metrics](const RouteRequest&) { return metricsText(metrics); },
        ShareRule::Exempt);
}

}  // namespace mcvr::server
