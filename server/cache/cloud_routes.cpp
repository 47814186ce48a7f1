#include "server/cache/cloud_routes.h"

#include <nlohmann/json.hpp>

#include "protocol/cloud_query.h"
#include "server/cache/cloud_audience.h"
#include "server/cache/cloud_download.h"
#include "server/catalogue/transfer_files.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

using beast_http::status;
using nlohmann::json;

json statusJson(const CatalogueVolume& v, const protocol::CloudParams& p, const CloudStatus& s,
                const std::optional<VolumeAccess::Ticket>& ticket) {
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
          {"precision", p.coding == ChunkCoding::Set ? json(preprocessOptions(p, v.info).precision)
                                                     : json(nullptr)}}},
        {"density", p.density.describe()},
        {"state", stateName(s.state)},
        {"progress", s.progress},
        {"hash", s.hash.empty() ? json(nullptr) : json(s.hash)}};
    if (p.residual == protocol::CloudParams::kAutoResidual)
        body["params"]["residual"] = "auto";
    else if (p.residual)
        body["params"]["residual"] = p.residual;
    if (s.state == CloudStatus::State::Building) body["phase"] = s.phase;
    if (s.state == CloudStatus::State::Ready) {
        body["url"] = "/api/v1/clouds/" + s.hash;
        if (ticket) {
            body["url"] = body["url"].get<std::string>() + "?ticket=" + ticket->text;
            body["urlExpires"] = ticket->expiry;
        }
        body["bytes"] = s.bytes;
    }
    return body;
}

Response requestCloud(const VolumeAccess& access, CloudCache& clouds, uint64_t maxSamples,
                      const RouteRequest& r) {
    const CatalogueVolume v = access.open(r.params[0], r.request);
    const protocol::CloudParams params = protocol::parseCloudQuery(
        r.target.query, maxSamples, TransferFiles(access.catalogue().root()).lookup());
    // A guarded volume's token holders are trusted with its budget alone.
    const CloudQuota quota =
        access.tokens().guards(v.name) ? CloudQuota::Exempt : CloudQuota::Counted;
    const CloudStatus s =
        clouds.request(v, params, protocol::parseBuildFlag(r.target.query), quota);
    if (s.state == CloudStatus::State::Failed)
        throw HttpError(ApiError::BuildFailed, "preprocessing " + v.name + " (" +
                                                   params.canonical() + ") failed: " + s.error);
    std::optional<VolumeAccess::Ticket> ticket;
    if (s.state == CloudStatus::State::Ready && access.tokens().guards(v.name))
        ticket = access.issue(UrlTickets::cloudSubject(s.hash), r.request);
    // 202: accepted and under way; the client polls the same URL.
    return jsonResponse(s.state == CloudStatus::State::Building ? status::accepted : status::ok,
                        statusJson(v, params, s, ticket));
}

[[noreturn]] void noCloud(const std::string& hash) {
    throw HttpError(ApiError::NotFound, "no cloud " + hash +
                                            " in the cache (request it through "
                                            "/api/v1/volumes/NAME/cloud)");
}

// An open volume's cloud is open to every request: its bytes are immutable,
// so caches in front of the server may keep them. A guarded volume's needs
// the volume's bearer token or a signed URL of it, which the cloud route
// gives its token holders; to anyone else it is as absent as a cloud the
// cache does not hold, so its hash alone opens nothing, nor tells that it
// exists while it is being built or checked.
Response downloadCloud(const VolumeAccess& access, VolumeHashCache& hashes, CloudCache& clouds,
                       const RouteRequest& r) {
    const std::string& hash = r.params[0];
    if (!CloudCache::isHash(hash))
        throw HttpError(ApiError::BadHash,
                        "'" + hash + "' is not a cloud hash: 32 lower-case hex digits");
    std::optional<PendingCloud> pending;
    const auto file = clouds.find(hash, &pending);
    if (!file && !pending) noCloud(hash);
    const CloudAudience audience =
        cloudAudience(access, hashes, file ? file->volumeHash : pending->volumeHash);
    std::string caching(kPublicCloudCaching);
    if (!audience.open)
        caching = access.admit(UrlTickets::cloudSubject(hash), audience.guardedBy, r.request,
                               VolumeAccess::ticketOf(r.target.query), [&hash] { noCloud(hash); });
    if (file) return cloudDownload(r.request, hash, *file, caching);
    HttpError wait(ApiError::NotReady,
                   "the cloud " + hash + " is being built or checked: try again shortly");
    wait.retryAfter = 1;
    throw wait;
}

}  // namespace

void addCloudRoutes(Router& router, const VolumeAccess& access, VolumeHashCache& hashes,
                    CloudCache& clouds, uint64_t maxSamples) {
    router.get("/api/v1/volumes/{name}/cloud",
               [&access, &clouds, maxSamples](const RouteRequest& r) {
                   return requestCloud(access, clouds, maxSamples, r);
               });
    router.get("/api/v1/clouds/{hash}", [&access, &hashes, &clouds](const RouteRequest& r) {
        return downloadCloud(access, hashes, clouds, r);
    });
}

}  // namespace mcvr::server
