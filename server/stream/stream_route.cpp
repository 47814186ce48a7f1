#include "server/stream/stream_route.h"

#include <boost/beast/websocket/rfc6455.hpp>

#include <algorithm>

#include "server/cache/cloud_audience.h"
#include "server/net/json_error.h"
#include "server/stream/cache_clouds.h"
#include "server/stream/stream_session.h"

namespace mcvr::server {
namespace {

using beast_http::status;

StringResponse upgradeRequired(const std::string& name) {
    StringResponse res = errorResponse(
        ApiError::UpgradeRequired,
        "/api/v1/volumes/" + name +
            "/stream is a WebSocket: connect with a WebSocket client (mcvr-client view)");
    res.set(beast_http::field::upgrade, "websocket");
    res.set(beast_http::field::connection, "Upgrade");
    return res;
}

StreamMachine::Shared sharedOf(const StreamContext& c) {
    return {c.limits,  c.http.limits.writeTimeout, c.maxSamples, c.metrics, c.http.metrics,
            c.http.log};
}

// The clouds a stream of `volume` (which the request may see) may send: an
// open one, or one that this volume's tokens open.
CacheClouds::Visible visibleTo(const VolumeAccess& access, VolumeHashCache& hashes,
                               const std::string& volume) {
    return [&access, &hashes, volume](const std::string& volumeHash) {
        const CloudAudience audience = cloudAudience(access, hashes, volumeHash);
        const auto& names = audience.guardedBy;
        return audience.open || std::find(names.begin(), names.end(), volume) != names.end();
    };
}

// Whether the upgrade's credential still opens the volume, as the upgrade
// asked it: the tokens file is re-read on change, so a token taken out of it
// ends the streams it opened.
StreamMachine::Admission admissionOf(const VolumeAccess& access, const std::string& volume,
                                     const Request& upgrade) {
    return [&access, volume, upgrade] {
        try {
            access.open(volume, upgrade);
            return true;
        } catch (const HttpError&) {
            return false;
        }
    };
}

std::variant<Response, Takeover> stream(const VolumeAccess& access, VolumeHashCache& hashes,
                                        StreamContext& context, const RouteRequest& r) {
    CatalogueVolume volume = access.open(r.params[0], r.request);
    if (!boost::beast::websocket::is_upgrade(r.request)) return upgradeRequired(r.params[0]);
    // A guarded volume's token holders are trusted with its budget alone.
    const CloudQuota quota =
        access.tokens().guards(volume.name) ? CloudQuota::Exempt : CloudQuota::Counted;
    CacheClouds::Visible visible = visibleTo(access, hashes, volume.name);
    StreamMachine::Admission admitted = admissionOf(access, volume.name, r.request);
    return Takeover([&context, volume = std::move(volume), quota, visible = std::move(visible),
                     admitted = std::move(admitted),
                     upgrade = r.request](TakenConnection&& connection) mutable {
        auto clouds = std::make_unique<CacheClouds>(context.clouds, volume, quota, visible);
        auto machine = std::make_unique<StreamMachine>(
            sharedOf(context), std::move(clouds), volume.name, connection.remote,
            StreamMachine::Clock::now(), std::move(admitted));
        auto session = std::make_shared<StreamSession>(
            std::move(connection.stream), std::move(machine), std::move(connection.lease));
        context.http.sessions.add(session);
        session->start(std::move(upgrade));
    });
}

}  // namespace

void addStreamRoutes(Router& router, const VolumeAccess& access, VolumeHashCache& hashes,
                     StreamContext& context) {
    router.getStream("/api/v1/volumes/{name}/stream",
                     {[&access, &hashes, &context](const RouteRequest& r) {
                          return stream(access, hashes, context, r);
                      },
                      "application/json"});
}

}  // namespace mcvr::server
