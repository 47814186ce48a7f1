#pragma once
// Everything `mcvr-server serve` can be told: where volumes and clouds live,
// where to listen, and the limits that keep one client from starving the
// others. Every size that comes from outside has a cap here, every wait a
// timeout.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>

#include "server/http/render_limits.h"

namespace mcvr::http {

/// Caps and timeouts of the HTTP server. A connection holds at most one
/// request and one response at a time: pipelined requests wait unread in
/// the socket until the response before them is written (a queue limit of
/// one, with reads paused while it is full).
struct ServerLimits {
    int maxConnections = 256;  ///< open connections; more are answered 503 and closed
    /// Keep-alive wait for the first byte of the next request.
    std::chrono::milliseconds idleTimeout{std::chrono::seconds(30)};
    /// Time for a whole request (header and body) once its first byte came:
    /// what ends slowloris-style partial requests.
    std::chrono::milliseconds readTimeout{std::chrono::seconds(10)};
    /// Time a response write may make no progress (per write of up to 32 KiB),
    /// so a slow but steady reader can download a large cloud.
    std::chrono::milliseconds writeTimeout{std::chrono::seconds(30)};
    uint32_t headerLimit = 8 * 1024;           ///< bytes of request line and header fields
    uint64_t bodyLimit = 16 * 1024;            ///< bytes of request body (the API takes none)
    size_t jobQueueLimit = 16;                 ///< cloud jobs waiting for a worker; more get 503
    uint64_t maxSamples = uint64_t(64) << 20;  ///< largest cloud a request may ask for
    /// How long a graceful shutdown waits for in-flight responses.
    std::chrono::milliseconds shutdownTimeout{std::chrono::seconds(10)};

    /// WebSocket streams. A stream connection counts against maxConnections.
    /// `hello` must come within streamIdleTimeout of the upgrade, and an ack
    /// within it of the last one while frames are unacknowledged; a peer that
    /// sends nothing at all (not even the pong to the server's ping) for that
    /// long is closed. A frame write must finish within writeTimeout.
    std::chrono::milliseconds streamIdleTimeout{std::chrono::seconds(30)};
    uint32_t streamMaxUnackedFrames = 2;       ///< 1 .. 64 (protocol/limits.h)
    uint32_t streamMaxFrameBytes = 64u << 20;  ///< payload cap of a frame
    /// Fault injection for resume tests and benches: after this many frames
    /// on one connection the server drops it without a close handshake, as a
    /// broken network would. 0 (the default) never drops.
    uint64_t dropStreamAfterFrames = 0;
};

/// Where the server finds its volumes and keeps its clouds, and where it listens.
struct ServerConfig {
    std::filesystem::path dataDir;   ///< volumes, and clouds made ahead next to them
    std::filesystem::path cacheDir;  ///< clouds/, locks/, volume-hashes.json
    std::filesystem::path webDir;    ///< the web viewer's files; empty serves no viewer
    std::string bind = "127.0.0.1";
    uint16_t port = 8080;  ///< 0 picks a free port (tests)
    int ioThreads = 2;     ///< threads running the network side
    int buildThreads = 1;  ///< cloud jobs run at once (each uses every core)
    ServerLimits limits;
    RenderLimits render;  ///< the image endpoints
};

}  // namespace mcvr::http
