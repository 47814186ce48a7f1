#pragma once
// Everything `mcvr-server serve` can be told: where volumes and clouds live,
// where to listen, and the limits that keep one client from starving the
// others, gathered from the rooms that enforce them.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "server/net/http_limits.h"
#include "server/render/render_limits.h"
#include "server/stream/stream_limits.h"

namespace mcvr::server {

/// The assembled HttpServer's limits: the transport's and the streams', and
/// what a request may ask the cloud cache to build. (protocol::ServerLimits
/// is what a stream's welcome tells the client of them.)
struct HttpServerLimits : HttpLimits, StreamLimits {
    size_t jobQueueLimit = 16;                    ///< cloud jobs waiting for a worker; more get 503
    uint64_t maxSamples = uint64_t(64) << 20;     ///< largest cloud a request may ask for
    uint64_t cacheMaxBytes = uint64_t(20) << 30;  ///< disk budget of built clouds; 0 for none
    uint64_t volumeMemoryBytes = uint64_t(1) << 30;  ///< volumes held for builds; 0 for none
    size_t maxCloudsPerVolume = 8;  ///< clouds clients may have built per volume; 0 for no limit
};

/// Where the server finds its volumes and keeps its clouds, and where it listens.
struct ServerConfig {
    std::filesystem::path dataDir;   ///< volumes, and clouds made ahead next to them
    std::filesystem::path cacheDir;  ///< clouds/, locks/, volume-hashes.json
    std::filesystem::path webDir;    ///< the web viewer's files; empty serves no viewer
    std::string bind = "127.0.0.1";
    /// The URL clients reach the server by ("https://name[/path]"): a name
    /// requests may use, and the start of the ids IIIF gives; empty for none.
    std::string publicUrl;
    std::vector<std::string> allowHosts;    ///< more names requests may use (--allow-host)
    std::vector<std::string> allowOrigins;  ///< other sites whose pages may open WebSockets
    std::vector<std::string> corsOrigins;   ///< other sites whose pages may read images, or "*"
    bool trustProxy = false;  ///< IIIF ids from the proxy's Forwarded, X-Forwarded-Proto/-Host
    uint16_t port = 8080;     ///< 0 picks a free port (tests)
    int ioThreads = 2;        ///< threads running the network side
    int buildThreads = 1;     ///< cloud jobs run at once (each uses every core)
    /// HTTPS and WSS instead of HTTP and WS on the same port and routes:
    /// the certificate chain and its key (PEM), both or neither.
    std::filesystem::path tlsCert, tlsKey;
    HttpServerLimits limits;
    RenderLimits render;  ///< the image endpoints
};

}  // namespace mcvr::server
