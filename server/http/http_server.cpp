#include "server/http/http_server.h"

#include <chrono>

#include "core/util/error.h"
#include "server/http/api_routes.h"
#include "server/http/iiif_route.h"
#include "server/http/render_route.h"

namespace mcvr::http {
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

CloudCache::Options cacheOptions(const ServerConfig& config, const VolumeCatalogue& catalogue) {
    return {config.cacheDir, catalogue.root(), config.buildThreads, config.limits.jobQueueLimit};
}

}  // namespace

HttpServer::HttpServer(ServerConfig config, ServerLog& log)
    : config_(std::move(config)),
      log_(log),
      catalogue_(config_.dataDir),
      hashes_(config_.cacheDir / "volume-hashes.json"),
      clouds_(cacheOptions(config_, catalogue_), hashes_, metrics_, log_),
      tokens_(config_.render.tokensFile.empty() ? VolumeTokens()
                                                : VolumeTokens(config_.render.tokensFile)),
      context_{config_, log_, metrics_, catalogue_, hashes_, clouds_, sessions_, tokens_},
      renders_(config_.render, clouds_, metrics_, tokens_),
      web_(config_.webDir),
      io_(std::max(1, config_.ioThreads)) {
    addApiRoutes(router_, context_);
    addRenderRoutes(router_, context_, renders_);
    addIiifRoutes(router_, context_, renders_);
    if (!config_.webDir.empty()) addWebRoutes(router_, web_);
    listener_ = std::make_shared<Listener>(
        io_, endpointOf(config_), context_, router_,
        [this](const std::shared_ptr<HttpSession>& session) { sessions_.add(session); });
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
    while (metrics_.connectionsOpen.load() > 0 && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (metrics_.connectionsOpen.load() > 0) {
        log_.event("shutdown", {{"closing", metrics_.connectionsOpen.load()},
                                {"why", "in-flight responses outlived the shutdown timeout"}});
        io_.stop();
    }
    for (auto& t : threads_)
        if (t.joinable()) t.join();
    threads_.clear();
}

}  // namespace mcvr::http
