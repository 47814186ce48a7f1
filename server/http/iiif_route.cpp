#include "server/http/iiif_route.h"

#include <nlohmann/json.hpp>

#include "server/http/iiif_request.h"
#include "server/http/json_error.h"
#include "server/http/volume_lookup.h"

namespace mcvr::http {
namespace {

const std::string kPrefix = "/iiif/3/";

// IIIF viewers load services from other origins.
template <class Message>
Message& crossOrigin(Message& m) {
    m.set(beast_http::field::access_control_allow_origin, "*");
    return m;
}

std::string serviceId(const RouteRequest& r) {
    const auto host = r.request.find(beast_http::field::host);
    const std::string authority =
        host == r.request.end() ? std::string("localhost") : std::string(host->value());
    return "http://" + authority + kPrefix + r.params[0];
}

// The volume of an identifier, once the caller may see it; a refusal otherwise.
std::optional<StringResponse> refusal(ServerContext& c, RenderService& renders,
                                      const RouteRequest& r, IiifIdentifier* id,
                                      std::optional<CatalogueVolume>* volume = nullptr) {
    if (!r.target.query.empty())
        throw HttpError(beast_http::status::bad_request, "bad_parameter",
                        "IIIF image requests take no query parameters");
    *id = parseIiifIdentifier(r.params[0]);
    const CatalogueVolume v = volumeNamed(c, id->volume);
    if (volume) *volume = v;
    return renders.tokens().refusal(id->volume, r.request);
}

Response info(ServerContext& c, RenderService& renders, const RouteRequest& r) {
    IiifIdentifier id;
    if (auto refused = refusal(c, renders, r, &id)) return std::move(*refused);
    StringResponse res = jsonResponse(
        beast_http::status::ok, iiifInfo(serviceId(r), renders.limits()), r.request.version());
    res.set(beast_http::field::content_type,
            "application/ld+json;profile=\"http://iiif.io/api/image/3/context.json\"");
    res.set(beast_http::field::cache_control, "public, max-age=3600");
    return crossOrigin(res);
}

void crossOriginAny(Response& response) {
    std::visit([](auto& m) { crossOrigin(m); }, response);
}

std::variant<Response, Deferred> image(ServerContext& c, RenderService& renders,
                                       const RouteRequest& r) {
    IiifIdentifier id;
    std::optional<CatalogueVolume> volume;
    if (auto refused = refusal(c, renders, r, &id, &volume)) return std::move(*refused);
    const RenderParams params =
        iiifRenderParams(id, r.params[1], r.params[2], r.params[3], r.params[4], renders.limits());
    auto answer = renders.answer(*volume, params, r.request);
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

Response base(ServerContext& c, RenderService& renders, const RouteRequest& r) {
    IiifIdentifier id;
    if (auto refused = refusal(c, renders, r, &id)) return std::move(*refused);
    EmptyResponse res{beast_http::status::see_other, r.request.version()};
    res.set(beast_http::field::location, serviceId(r) + "/info.json");
    return crossOrigin(res);
}

}  // namespace

void addIiifRoutes(Router& router, ServerContext& c, RenderService& renders) {
    router.get("/iiif/3/{id}",
               [&c, &renders](const RouteRequest& r) { return base(c, renders, r); });
    router.get("/iiif/3/{id}/info.json",
               [&c, &renders](const RouteRequest& r) { return info(c, renders, r); });
    router.getDeferred("/iiif/3/{id}/{region}/{size}/{rotation}/{file}",
                       [&c, &renders](const RouteRequest& r) { return image(c, renders, r); });
}

}  // namespace mcvr::http
