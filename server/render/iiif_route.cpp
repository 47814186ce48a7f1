#include "server/render/iiif_route.h"

#include <nlohmann/json.hpp>

#include "protocol/iiif_request.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

const std::string kPrefix = "/iiif/3/";

// IIIF viewers load services from other origins.
template <class Message>
Message& crossOrigin(Message& m) {
    m.set(beast_http::field::access_control_allow_origin, "*");
    return m;
}

// The session has checked the Host (HostPolicy): it is a name or an
// address of this server and needs no escaping.
std::string serviceId(const HostPolicy& hosts, const RouteRequest& r) {
    return hosts.baseUrl(r.request[beast_http::field::host]) + kPrefix + r.params[0];
}

// The identifier's volume, if the caller may see it (VolumeAccess throws otherwise).
CatalogueVolume identified(const VolumeAccess& access, const RouteRequest& r,
                           protocol::IiifIdentifier* id) {
    if (!r.target.query.empty())
        throw HttpError(ApiError::BadParameter, "IIIF image requests take no query parameters");
    *id = protocol::parseIiifIdentifier(r.params[0]);
    return access.open(id->volume, r.request);
}

Response info(const VolumeAccess& access, RenderService& renders, const HostPolicy& hosts,
              const RouteRequest& r) {
    protocol::IiifIdentifier id;
    identified(access, r, &id);
    StringResponse res = jsonResponse(
        beast_http::status::ok,
        protocol::iiifInfo(serviceId(hosts, r), imageCaps(renders.limits())), r.request.version());
    res.set(beast_http::field::content_type,
            "application/ld+json;profile=\"http://iiif.io/api/image/3/context.json\"");
    res.set(beast_http::field::cache_control, "public, max-age=3600");
    return crossOrigin(res);
}

void crossOriginAny(Response& response) {
    std::visit([](auto& m) { crossOrigin(m); }, response);
}

std::variant<Response, Deferred> image(const VolumeAccess& access, RenderService& renders,
                                       const RouteRequest& r) {
    protocol::IiifIdentifier id;
    const CatalogueVolume volume = identified(access, r, &id);
    const RenderParams params{protocol::iiifImageQuery(id, r.params[1], r.params[2], r.params[3],
                                                       r.params[4], imageCaps(renders.limits()))};
    auto answer = renders.answer(volume, params, r.request);
    if (auto* now = std::get_if<Response>(&answer)) {
        crossOriginAny(*now);
        return std::move(*now);
    }
    return Deferred([render = std::move(std::get<Deferred>(answer))](Responder done) {
        render([done = std::move(done)](Response&& response) {
            crossOriginAny(response);
            done(std::move(response));
        });
    });
}

Response base(const VolumeAccess& access, const HostPolicy& hosts, const RouteRequest& r) {
    protocol::IiifIdentifier id;
    identified(access, r, &id);
    EmptyResponse res{beast_http::status::see_other, r.request.version()};
    res.set(beast_http::field::location, serviceId(hosts, r) + "/info.json");
    return crossOrigin(res);
}

}  // namespace

void addIiifRoutes(Router& router, const VolumeAccess& access, RenderService& renders,
                   const HostPolicy& hosts) {
    router.get("/iiif/3/{id}",
               [&access, &hosts](const RouteRequest& r) { return base(access, hosts, r); });
    router.get("/iiif/3/{id}/info.json", [&access, &renders, &hosts](const RouteRequest& r) {
        return info(access, renders, hosts, r);
    });
    router.getDeferred(
        "/iiif/3/{id}/{region}/{size}/{rotation}/{file}",
        [&access, &renders](const RouteRequest& r) { return image(access, renders, r); });
}

}  // namespace mcvr::server
