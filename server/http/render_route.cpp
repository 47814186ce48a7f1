#include "server/http/render_route.h"

#include "server/http/volume_lookup.h"

namespace mcvr::http {
namespace {

Response renderImage(ServerContext& c, RenderService& renders, const RouteRequest& r) {
    const CatalogueVolume volume = volumeNamed(c, r.params[0]);
    const auto accept = r.request.find(beast_http::field::accept);
    const std::string acceptText =
        accept == r.request.end() ? std::string() : std::string(accept->value());
    // The tokens come before the parameters, so that a refused client
    // learns nothing from the parameter errors either.
    if (auto refused = renders.tokens().refusal(volume.name, r.request)) return std::move(*refused);
    return renders.respond(volume, parseRenderParams(r.target.query, acceptText, renders.limits()),
                           r.request);
}

}  // namespace

void addRenderRoutes(Router& router, ServerContext& c, RenderService& renders) {
    router.get("/api/v1/volumes/{name}/render",
               [&c, &renders](const RouteRequest& r) { return renderImage(c, renders, r); });
}

}  // namespace mcvr::http
