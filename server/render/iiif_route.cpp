#include "server/render/iiif_route.h"

#include <nlohmann/json.hpp>

#include "protocol/iiif_request.h"
#include "server/net/json_error.h"
#include "server/render/image_cross_origin.h"

namespace mcvr::server {
namespace {

const std::string kPrefix = "/iiif/3/";

// The identifier is escaped as IIIF asks, so that a client reading the id
// back names the same view; the base is checked (HostPolicy::baseUrl).
std::string serviceId(const HostPolicy& hosts, const RouteRequest& r) {
    return hosts.baseUrl(r.request, r.secure) + kPrefix + percentEncodeSegment(r.params[0]);
}

// The identifier's volume, if the caller may see it (VolumeAccess throws otherwise).
CatalogueVolume identified(const VolumeAccess& access, const RouteRequest& r,
                           protocol::IiifIdentifier* id) {
    const std::string ticket = VolumeAccess::ticketOf(r.target.query);
    if (r.target.query.size() != (ticket.empty() ? 0u : 1u))
        throw HttpError(ApiError::BadParameter,
                        "IIIF image requests take no query parameters but a signed URL's ticket");
    *id = protocol::parseIiifIdentifier(r.params[0]);
    return access.openImages(id->volume, r.request, ticket);
}

// The volume a CORS rule looks at; a malformed identifier names none, and
// its request gets its 400 as any other.
std::string volumeOf(const RouteRequest& r) {
    try {
        return protocol::parseIiifIdentifier(r.params[0]).volume;
    } catch (const std::exception&) {
        return "";
    }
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
    // A guarded volume's info is its token holder's alone (as its images are).
    const bool credentialed = VolumeAccess::credentialed(r.request);
    res.set(beast_http::field::cache_control,
            credentialed ? "private, max-age=3600" : "public, max-age=3600");
    return res;
}

std::variant<Response, Deferred> image(const VolumeAccess& access, RenderService& renders,
                                       const RouteRequest& r) {
    protocol::IiifIdentifier id;
    const CatalogueVolume volume = identified(access, r, &id);
    const RenderParams params{protocol::iiifImageQuery(id, r.params[1], r.params[2], r.params[3],
                                                       r.params[4], imageCaps(renders.limits()))};
    return renders.answer(volume, params, r.request);
}

Response base(const VolumeAccess& access, const HostPolicy& hosts, const RouteRequest& r) {
    protocol::IiifIdentifier id;
    identified(access, r, &id);
    EmptyResponse res{beast_http::status::see_other, r.request.version()};
    res.set(beast_http::field::location, serviceId(hosts, r) + "/info.json");
    return res;
}

}  // namespace

void addIiifRoutes(Router& router, const VolumeAccess& access, RenderService& renders,
                   const HttpContext& http) {
    const HostPolicy& hosts = http.hosts;
    router.get(kPrefix + "{id}",
               [&access, &hosts](const RouteRequest& r) { return base(access, hosts, r); });
    router.get(kPrefix + "{id}/info.json", [&access, &renders, &hosts](const RouteRequest& r) {
        return info(access, renders, hosts, r);
    });
    router.getDeferred(
        kPrefix + "{id}/{region}/{size}/{rotation}/{file}",
        [&access, &renders](const RouteRequest& r) { return image(access, renders, r); });
    // IIIF viewers load services from other origins: public views are
    // every site's unless --cors-origin says otherwise.
    for (const char* tail : {"{id}", "{id}/info.json", "{id}/{region}/{size}/{rotation}/{file}"})
        router.shareCrossOrigin(kPrefix + tail, imageCrossOrigin(http.cors, access, volumeOf,
                                                                 CorsPolicy::Fallback::AnyOrigin));
}

}  // namespace mcvr::server
