#pragma once
// The caps and timeouts every HTTP connection of a server lives under,
// whichever route it asks for: how many connections, how long a request
// may take to arrive, how long a response may stall, how large a request
// may be. Every size that comes from outside has a cap here, every wait a
// timeout.

#include <chrono>
#include <cstdint>

namespace mcvr::server {

/// A connection holds at most one request and one response at a time:
/// pipelined requests wait unread in the socket until the response before
/// them is written (a queue limit of one, with reads paused while it is full).
struct HttpLimits {
    int maxConnections = 256;  ///< open connections; more are answered 503 and closed
    /// Per-client shares (ClientShares), 0 for none: open connections of one
    /// client, and its requests a second with the burst it may spend at once.
    /// Behind a reverse proxy every client has the proxy's address: turn them
    /// off there and let the proxy share (nginx's limit_conn, limit_req).
    int clientConnections = 32;
    double clientRequestRate = 50.0;
    double clientRequestBurst = 100.0;
    /// Connections beyond the shares and the limit that may ask only the
    /// exempt routes, in all and per client, and the time one may take to
    /// send its one request.
    int reserveConnections = 16;
    int reservePerClient = 2;
    std::chrono::milliseconds reserveTimeout{std::chrono::seconds(1)};
    /// Keep-alive wait for the first byte of the next request.
    std::chrono::milliseconds idleTimeout{std::chrono::seconds(30)};
    /// Time for a whole request (header and body) once its first byte came:
    /// what ends slowloris-style partial requests.
    std::chrono::milliseconds readTimeout{std::chrono::seconds(10)};
    /// Time a response write may make no progress (per write of up to 32 KiB),
    /// so a slow but steady reader can download a large cloud.
    std::chrono::milliseconds writeTimeout{std::chrono::seconds(30)};
    uint32_t headerLimit = 8 * 1024;  ///< bytes of request line and header fields
    uint64_t bodyLimit = 16 * 1024;   ///< bytes of request body (the API takes none)
    /// How long a graceful shutdown waits for in-flight responses.
    std::chrono::milliseconds shutdownTimeout{std::chrono::seconds(10)};
};

}  // namespace mcvr::server
