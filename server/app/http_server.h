#pragma once
// `mcvr-server serve` as an object: every room (the volume catalogue, the
// cloud cache, the streams, the image endpoints) with its routes on one
// router, and the network threads, started and stopped together. Tests
// run one in-process on an ephemeral loopback port; the serve command runs
// one until SIGINT or SIGTERM.

#include <memory>
#include <thread>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ssl/context.hpp>

#include "server/app/server_config.h"
#include "server/app/server_metrics.h"
#include "server/app/web_assets.h"
#include "server/cache/cloud_cache.h"
#include "server/catalogue/volume_access.h"
#include "server/catalogue/volume_hash_cache.h"
#include "server/net/http_context.h"
#include "server/net/listener.h"
#include "server/net/router.h"
#include "server/render/render_service.h"
#include "server/stream/stream_context.h"

namespace mcvr::server {

class HttpServer {
  public:
    /// Opens the catalogue and the cache, reads the TLS certificate and key
    /// when given, and binds the listening socket (nothing is served before
    /// start()). Throws Error for a data folder that cannot be read, a cache
    /// folder that cannot be written, a certificate or key that cannot be
    /// used, or an address that cannot be bound.
    HttpServer(ServerConfig config, ServerLog& log);
    ~HttpServer();  ///< stop()
    HttpServer(const HttpServer&) = delete;
    HttpServer& operator=(const HttpServer&) = delete;

    uint16_t port() const { return listener_->port(); }
    /// Whether it speaks HTTPS and WSS.
    bool secure() const { return tls_ != nullptr; }
    ServerMetrics& metrics() { return metrics_; }
    VolumeCatalogue& catalogue() { return catalogue_; }

    /// Starts accepting on config.ioThreads threads and returns.
    void start();
    /// Graceful shutdown: stops accepting, closes idle connections, lets
    /// in-flight responses finish (for up to limits.shutdownTimeout, then
    /// closes the rest), stops the cloud jobs and joins every thread.
    /// Idempotent; call from any thread but the server's own.
    void stop();

  private:
    ServerConfig config_;
    ServerLog& log_;
    ServerMetrics metrics_;
    VolumeCatalogue catalogue_;
    VolumeHashCache hashes_;
    CloudCache clouds_;
    SessionRegistry sessions_;
    VolumeTokens tokens_;
    UrlTickets tickets_;
    VolumeAccess access_;
    HostPolicy hosts_;
    CorsPolicy cors_;
    ClientShares shares_;  ///< before io_: the sessions it destroys hold leases of it
    HttpContext http_;
    StreamContext streams_;
    RenderService renders_;
    WebAssets web_;
    Router router_;
    std::unique_ptr<boost::asio::ssl::context> tls_;  ///< before io_: its sessions use it
    boost::asio::io_context io_;
    std::shared_ptr<Listener> listener_;
    std::vector<std::thread> threads_;
    bool stopped_ = false;
};

}  // namespace mcvr::server
