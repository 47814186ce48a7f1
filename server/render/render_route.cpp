#include "server/render/render_route.h"

#include <boost/beast/websocket/rfc6455.hpp>

#include "server/catalogue/transfer_files.h"
#include "server/net/json_error.h"
#include "server/render/image_cross_origin.h"
#include "server/render/progressive_session.h"
#include "server/render/render_socket_session.h"

namespace mcvr::server {
namespace {

protocol::TransferLookup transfersOf(const VolumeAccess& access) {
    return TransferFiles(access.catalogue().root()).lookup();
}

std::string acceptOf(const Request& request) {
    const auto accept = request.find(beast_http::field::accept);
    return accept == request.end() ? std::string() : std::string(accept->value());
}

// The image parameters of a query: all of it but the signed URL's ticket,
// which opened the volume and is no part of the image (nor of its tag).
protocol::Query imageQuery(const RouteRequest& r) {
    protocol::Query query = r.target.query;
    query.erase("ticket");
    return query;
}

CatalogueVolume openImages(const VolumeAccess& access, const RouteRequest& r) {
    return access.openImages(r.params[0], r.request, VolumeAccess::ticketOf(r.target.query));
}

std::variant<Response, Deferred> renderImage(const VolumeAccess& access, RenderService& renders,
                                             const RouteRequest& r) {
    // The volume and its tokens come before the parameters, so that a
    // refused client learns nothing from the parameter errors either.
    const CatalogueVolume volume = openImages(access, r);
    const std::string acceptText = acceptOf(r.request);
    return renders.answer(
        volume, parseRenderParams(imageQuery(r), acceptText, renders.limits(), transfersOf(access)),
        r.request);
}

constexpr const char* kImageRoute = "/api/v1/volumes/{name}/render";
constexpr const char* kStreamRoute = "/api/v1/volumes/{name}/render/stream";

// The same checks as the image, in the same order; then the connection
// goes to a ProgressiveSession, which writes the stream.
std::variant<Response, Takeover> renderStream(const VolumeAccess& access, HttpContext& c,
                                              RenderService& renders, const RouteRequest& r) {
    const CatalogueVolume volume = openImages(access, r);
    ProgressiveSession::StreamRequest stream;
    stream.params = parseRenderParams(imageQuery(r), acceptOf(r.request), renders.limits(),
                                      transfersOf(access));
    stream.start = renders.startProgressive(volume, stream.params);
    stream.route = kStreamRoute;
    stream.method = std::string(r.request.method_string());
    stream.target = std::string(r.request.target());
    stream.version = r.request.version();
    stream.crossOrigin = r.crossOrigin;
    return Takeover([&c, &renders, stream](TakenConnection&& connection) mutable {
        stream.remote = connection.remote;
        auto session = std::make_shared<ProgressiveSession>(std::move(connection), c, renders,
                                                            std::move(stream));
        c.sessions.add(session);
        session->start();
    });
}

// The WebSocket variant: the same volume and token checks, then the
// upgrade is completed by a RenderSocketSession, which reads the views.
std::variant<Response, Takeover> renderSocket(const VolumeAccess& access, HttpContext& c,
                                              RenderService& renders,
                                              std::chrono::milliseconds idleTimeout,
                                              const RouteRequest& r) {
    const CatalogueVolume volume = openImages(access, r);
    if (!boost::beast::websocket::is_upgrade(r.request))
        throw HttpError(ApiError::UpgradeRequired,
                        "/render/ws is a WebSocket: send the upgrade request (or use "
                        "/render/stream for a multipart stream)");
    const Request upgrade = r.request;
    return Takeover([&c, &renders, idleTimeout, volume, upgrade,
                     transfers = transfersOf(access)](TakenConnection&& connection) {
        auto session = std::make_shared<RenderSocketSession>(std::move(connection), c, idleTimeout,
                                                             renders, volume, transfers);
        c.sessions.add(session);
        session->start(upgrade);
    });
}

}  // namespace

void addRenderRoutes(Router& router, const VolumeAccess& access, HttpContext& http,
                     RenderService& renders, std::chrono::milliseconds socketIdleTimeout) {
    router.getDeferred(kImageRoute, [&access, &renders](const RouteRequest& r) {
        return renderImage(access, renders, r);
    });
    router.getStream(kStreamRoute,
                     {[&access, &http, &renders](const RouteRequest& r) {
                          return renderStream(access, http, renders, r);
                      },
                      std::string("multipart/x-mixed-replace; boundary=") + kFrameBoundary});
    router.getStream("/api/v1/volumes/{name}/render/ws",
                     {[&access, &http, &renders, socketIdleTimeout](const RouteRequest& r) {
                          return renderSocket(access, http, renders, socketIdleTimeout, r);
                      },
                      "application/json"});
    // The WebSocket is no fetch: pages of other sites open it as HostPolicy says.
    for (const char* pattern : {kImageRoute, kStreamRoute})
        router.shareCrossOrigin(
            pattern, imageCrossOrigin(
                         http.cors, access, [](const RouteRequest& r) { return r.params[0]; },
                         CorsPolicy::Fallback::None));
}

}  // namespace mcvr::server
