#include "server/catalogue/catalogue_routes.h"

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/image/image_quantization.h"
#include "server/net/json_error.h"

namespace mcvr::server {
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

// The windows the `window` parameter takes by name, so that clients need
// not know them.
json windowPresetList() {
    json list = json::array();
    for (const WindowPreset& p : windowPresets())
        list.push_back({{"name", p.name}, {"low", p.low()}, {"high", p.high()}});
    return list;
}

StringResponse volumeList(const VolumeAccess& access, const RouteRequest& r) {
    json list = json::array();
    for (const CatalogueVolume& v : access.list(r.request)) list.push_back(volumeSummary(v));
    return jsonResponse(status::ok, {{"volumes", list}, {"windowPresets", windowPresetList()}});
}

// The list as a request without a token sees it (the volumes no token
// guards), kept with the listing it was made from: with thousands of
// volumes its JSON costs far more than a copy.
class OpenList {
  public:
    Response get(const VolumeAccess& access, const RouteRequest& r) {
        if (r.request.count(beast_http::field::authorization)) return volumeList(access, r);
        const uint64_t generation = access.catalogue().generation();
        {
            std::lock_guard lock(mutex_);
            if (response_ && generation_ == generation) return *response_;
        }
        auto response = std::make_shared<const StringResponse>(volumeList(access, r));
        std::lock_guard lock(mutex_);
        generation_ = generation;
        response_ = response;
        return *response;
    }

  private:
    std::mutex mutex_;
    uint64_t generation_ = 0;
    std::shared_ptr<const StringResponse> response_;
};

Response describeVolume(const VolumeAccess& access, VolumeHashCache& hashes,
                        const RouteRequest& r) {
    const CatalogueVolume v = access.open(r.params[0], r.request);
    json body = volumeSummary(v);
    body["voxels"] = v.info.voxelCount();
    body["boundingRadius"] = v.info.boundingRadius();
    const auto hash = hashes.find(v);
    body["hash"] = hash ? json(*hash) : json(nullptr);
    body["samplesForOneGrayLevel"] = {{"brightness", kDefaultBrightness}, {"sizes", budgets()}};
    body["cloudUrl"] = kVolumes + v.name + "/cloud";
    body["streamUrl"] = kVolumes + v.name + "/stream";
    return jsonResponse(status::ok, body);
}

// A signed URL's ticket for the volume's image routes, made for the bearer
// token of the request (a ticket does not make another: it would outlive
// its own expiry). An open volume needs none.
Response imageTicket(const VolumeAccess& access, const RouteRequest& r) {
    if (!VolumeTokens::hasBearerToken(r.request) && !VolumeAccess::ticketOf(r.target.query).empty())
        throw HttpError(ApiError::Unauthorized,
                        "a signed URL's ticket is made with the volume's bearer token (send "
                        "Authorization: Bearer TOKEN), not with another ticket");
    const CatalogueVolume v = access.open(r.params[0], r.request);
    json body = {{"volume", v.name}, {"ticket", nullptr}, {"expires", nullptr}};
    if (access.tokens().guards(v.name)) {
        const auto ticket = access.issue(UrlTickets::volumeSubject(v.name), r.request);
        body["ticket"] = ticket.text;
        body["expires"] = ticket.expiry;
    }
    StringResponse res = jsonResponse(status::ok, body);
    res.set(beast_http::field::cache_control, "no-store");
    return res;
}

}  // namespace

void addCatalogueRoutes(Router& router, const VolumeAccess& access, VolumeHashCache& hashes) {
    auto open = std::make_shared<OpenList>();
    router.get("/api/v1/volumes",
               [&access, open](const RouteRequest& r) { return open->get(access, r); });
    router.get("/api/v1/volumes/{name}", [&access, &hashes](const RouteRequest& r) {
        return describeVolume(access, hashes, r);
    });
    router.get("/api/v1/volumes/{name}/ticket",
               [&access](const RouteRequest& r) { return imageTicket(access, r); });
}

}  // namespace mcvr::server
