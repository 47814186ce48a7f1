#include "server/http/api_routes.h"

#include <nlohmann/json.hpp>

#include "core/render/image_quantization.h"
#include "core/util/parse.h"
#include "server/http/cloud_download.h"
#include "server/http/json_error.h"
#include "server/http/volume_lookup.h"

namespace mcvr::http {
namespace {

using beast_http::status;
using nlohmann::json;

const std::string kVolumes = "/api/v1/volumes/";

json volumeSummary(const CatalogueVolume& v) {
    const VolumeInfo& i = v.info;
    return {{"name", v.name},
            {"dims", {i.dims[0], i.dims[1], i.dims[2]}},
            {"spacing", {i.spacing.x, i.spacing.y, i.spacing.z}},
            {"type", scalarName(i.type)},
            {"fileBytes", v.fileBytes},
            {"url", kVolumes + v.name}};
}

json budgets() {
    json b = json::object();
    for (int side : {256, 512, 1024})
        b[std::to_string(side) + "x" + std::to_string(side)] =
            samplesForOneGrayLevel({side, side}, kDefaultBrightness);
    return b;
}

Response health(const RouteRequest&) {
    return jsonResponse(status::ok, {{"status", "ok"}});
}

// A volume guarded by tokens is listed only for a request that carries one
// of them, as its own routes answer only such requests.
Response listVolumes(ServerContext& c, const RouteRequest& r) {
    json list = json::array();
    for (const CatalogueVolume& v : c.catalogue.list())
        if (!c.tokens.refusal(v.name, r.request)) list.push_back(volumeSummary(v));
    return jsonResponse(status::ok, {{"volumes", list}});
}

Response describeVolume(ServerContext& c, const RouteRequest& r) {
    const CatalogueVolume v = volumeNamed(c, r.params[0]);
    if (auto refused = c.tokens.refusal(v.name, r.request)) return std::move(*refused);
    json body = volumeSummary(v);
    body["voxels"] = v.info.voxelCount();
    body["boundingRadius"] = v.info.boundingRadius();
    const auto hash = c.hashes.find(v);
    body["hash"] = hash ? json(*hash) : json(nullptr);
    body["samplesForOneGrayLevel"] = {{"brightness", kDefaultBrightness}, {"sizes", budgets()}};
    body["cloudUrl"] = kVolumes + v.name + "/cloud";
    body["streamUrl"] = kVolumes + v.name + "/stream";
    return jsonResponse(status::ok, body);
}

bool buildFlag(const RouteRequest& r) {
    auto it = r.target.query.find("build");
    if (it == r.target.query.end()) return true;
    if (it->second == "1" || it->second == "true") return true;
    if (it->second == "0" || it->second == "false") return false;
    throw HttpError(status::bad_request, "bad_parameter",
                    "parameter 'build': '" + it->second + "'; expected 1, 0, true or false");
}

json statusJson(const CatalogueVolume& v, const CloudParams& p, const CloudStatus& s) {
    json body = {
        {"volume", v.name},
        {"params",
         {{"samples", p.samples},
          {"method", methodName(p.method)},
          {"kernel", kernelName(p.kernel)},
          {"seed", p.seed},
          {"normals", p.normals},
          {"chunks", p.chunks.toString()},
          {"coding", codingName(p.coding)},
          {"precision", p.coding == ChunkCoding::Set ? json(p.preprocessOptions(v.info).precision)
                                                     : json(nullptr)}}},
        {"state", stateName(s.state)},
        {"progress", s.progress},
        {"hash", s.hash.empty() ? json(nullptr) : json(s.hash)}};
    if (s.state == CloudStatus::State::Building) body["phase"] = s.phase;
    if (s.state == CloudStatus::State::Ready) {
        body["url"] = "/api/v1/clouds/" + s.hash;
        body["bytes"] = s.bytes;
    }
    return body;
}

Response requestCloud(ServerContext& c, const RouteRequest& r) {
    const CatalogueVolume v = volumeNamed(c, r.params[0]);
    if (auto refused = c.tokens.refusal(v.name, r.request)) return std::move(*refused);
    const CloudParams params = parseCloudParams(r.target.query, c.config.limits.maxSamples);
    const CloudStatus s = c.clouds.request(v, params, buildFlag(r));
    if (s.state == CloudStatus::State::Failed)
        throw HttpError(
            status::internal_server_error, "build_failed",
            "preprocessing " + v.name + " (" + params.canonical() + ") failed: " + s.error);
    // 202: accepted and under way; the client polls the same URL.
    return jsonResponse(s.state == CloudStatus::State::Building ? status::accepted : status::ok,
                        statusJson(v, params, s));
}

// Reached only by requests that are not a WebSocket upgrade (HttpSession
// hands those over to a StreamSession).
// An upgrade refused for its token comes here too, and gets 401 or 403.
Response stream(ServerContext& c, const RouteRequest& r) {
    const CatalogueVolume v = volumeNamed(c, r.params[0]);
    if (auto refused = c.tokens.refusal(v.name, r.request)) return std::move(*refused);
    StringResponse res = errorResponse(
        status::upgrade_required, "upgrade_required",
        "/api/v1/volumes/" + r.params[0] +
            "/stream is a WebSocket: connect with a WebSocket client (mcvr-client view)");
    res.set(beast_http::field::upgrade, "websocket");
    res.set(beast_http::field::connection, "Upgrade");
    return res;
}

// Open to every request, tokens or not: a cloud's hash is learnt only from
// the guarded cloud route, is not guessable (128 bits), and names immutable
// bytes, so the URL itself is the capability, and caches in front of the
// server (which keep no Authorization) can serve it.
Response downloadCloud(ServerContext& c, const RouteRequest& r) {
    const std::string& hash = r.params[0];
    if (!CloudCache::isHash(hash))
        throw HttpError(status::bad_request, "bad_hash",
                        "'" + hash + "' is not a cloud hash: 32 lower-case hex digits");
    bool checking = false;
    const auto file = c.clouds.find(hash, &checking);
    if (file) return cloudDownload(r.request, hash, *file);
    if (!checking)
        throw HttpError(status::not_found, "not_found",
                        "no cloud " + hash +
                            " in the cache (request it through "
                            "/api/v1/volumes/NAME/cloud)");
    HttpError wait(status::service_unavailable, "not_ready",
                   "the cloud " + hash + " is being built or checked: try again shortly");
    wait.retryAfter = 1;
    throw wait;
}

Response metrics(ServerContext& c) {
    StringResponse res{status::ok, 11};
    res.set(beast_http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
    res.set(beast_http::field::cache_control, "no-store");
    res.body() = c.metrics.text();
    res.prepare_payload();
    return res;
}

}  // namespace

void addApiRoutes(Router& router, ServerContext& c) {
    router.get("/healthz", health);
    router.get("/metrics", [&c](const RouteRequest&) { return metrics(c); });
    router.get("/api/v1/volumes", [&c](const RouteRequest& r) { return listVolumes(c, r); });
    router.get("/api/v1/volumes/{name}",
               [&c](const RouteRequest& r) { return describeVolume(c, r); });
    router.get("/api/v1/volumes/{name}/cloud",
               [&c](const RouteRequest& r) { return requestCloud(c, r); });
    router.get("/api/v1/volumes/{name}/stream",
               [&c](const RouteRequest& r) { return stream(c, r); });
    router.get("/api/v1/clouds/{hash}",
               [&c](const RouteRequest& r) { return downloadCloud(c, r); });
}

}  // namespace mcvr::http
