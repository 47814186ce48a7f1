#include "server/app/http_server.h"

#include <chrono>

#include "core/util/error.h"
#include "server/app/status_routes.h"
#include "server/cache/cloud_routes.h"
#include "server/catalogue/catalogue_routes.h"
#include "server/net/tls_context.h"
#include "server/render/iiif_route.h"
#include "server/render/render_params.h"
#include "server/render/render_route.h"
#include "server/stream/stream_route.h"

namespace mcvr::server {
namespace net = boost::asio;

namespace {

net::ip::tcp::endpoint endpointOf(const ServerConfig& config) {
    boost::system::error_code ec;
    const auto address = net::ip::make_address(config.bind, ec);
    if (ec)
        throw ArgumentError("--bind " + config.bind +
                            ": not an IP address (use 127.0.0.1, ::1, or 0.0.0.0 for all)");
    return {address, config.port};
}

std::unique_ptr<net::ssl::context> tlsOf(const ServerConfig& config) {
    if (config.tlsCert.empty() && config.tlsKey.empty()) return nullptr;
    if (config.tlsCert.empty() || config.tlsKey.empty())
        throw ArgumentError("TLS needs both --tls-cert FILE and --tls-key FILE");
    return makeServerTlsContext(config.tlsCert, config.tlsKey);
}

CloudCache::Options cacheOptions(const ServerConfig& config, const VolumeCatalogue& catalogue) {
    return {config.cacheDir,
            catalogue.root(),
            config.buildThreads,
            config.limits.jobQueueLimit,
            config.limits.cacheMaxBytes,
            config.limits.maxCloudsPerVolume,
            config.limits.volumeMemoryBytes,
            imageClouds(config.render)};
}

}  // namespace

HttpServer::HttpServer(ServerConfig config, ServerLog& log)
    : config_(std::move(config)),
      log_(log),
      catalogue_(config_.dataDir),
      hashes_(config_.cacheDir / "volume-hashes.json"),
      clouds_(cacheOptions(config_, catalogue_), hashes_, metrics_.cache, log_),
      tokens_(config_.render.tokensFile, &log_),
      tickets_(config_.render.urlKeyFile.empty()
                   ? UrlTickets::withRandomKey()
                   : UrlTickets::fromKeyFile(config_.render.urlKeyFile)),
      access_(catalogue_, tokens_, tickets_, config_.render.urlLifetime),
      hosts_({config_.bind, config_.publicUrl, config_.allowHosts, config_.allowOrigins,
              config_.trustProxy}),
      cors_(config_.corsOrigins),
      shares_(config_.limits, metrics_.http, config_.trustProxy),
      http_{config_.limits, log_, metrics_.http, sessions_, shares_, hosts_, cors_},
      streams_{http_, config_.limits, metrics_.stream, clouds_, config_.limits.maxSamples},
      renders_(config_.render, clouds_, metrics_.render),
      web_(config_.webDir),
      tls_(tlsOf(config_)),
      io_(std::max(1, config_.ioThreads)) {
    addStatusRoutes(router_, metrics_);
    addCatalogueRoutes(router_, access_, hashes_);
    addCloudRoutes(router_, access_, hashes_, clouds_, config_.limits.maxSamples);
    addStreamRoutes(router_, access_, hashes_, streams_);
    // The render WebSocket follows the streams' idle timeout.
    addRenderRoutes(router_, access_, http_, renders_, config_.limits.streamIdleTimeout);
    addIiifRoutes(router_, access_, renders_, http_);
    if (!config_.webDir.empty()) addWebRoutes(router_, web_);
    listener_ = std::make_shared<Listener>(io_, endpointOf(config_), http_, router_, tls_.get());
}

HttpServer::~HttpServer() {
    stop();
}

void HttpServer::start() {
    listener_->start();
    for (int i = 0; i < std::max(1, config_.ioThreads); ++i)
        threads_.emplace_back([this] { io_.run(); });
}

void HttpServer::stop() {
    if (stopped_) return;
    stopped_ = true;
    listener_->stop();
    sessions_.stopAll();
    clouds_.stop();
    renders_.stop();  // the stream workers, told to stop by their sessions
    // The io_context has no work guard: once the listener and the last
    // session are gone its threads return on their own.
    const auto deadline = std::chrono::steady_clock::now() + config_.limits.shutdownTimeout;
    while (metrics_.http.connectionsOpen.load() > 0 && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (metrics_.http.connectionsOpen.load() > 0) {
        log_.event("shutdown", {{"closing", metrics_.http.connectionsOpen.load()},
                                {"why", "in-flight responses outlived the shutdown timeout"}});
        io_.stop();
    }
    for (auto& t : threads_)
        if (t.joinable()) t.join();
    threads_.clear();
}

}  // namespace mcvr::server
