#pragma once
// The caps and timeouts of the WebSocket cloud streams. A stream connection
// counts against the transport's connection limit (HttpLimits), and its
// frame writes must finish within the transport's write timeout.

#include <chrono>
#include <cstdint>

namespace mcvr::server {

struct StreamLimits {
    /// `hello` must come within streamIdleTimeout of the upgrade, and an ack
    /// within it of the last one while frames are unacknowledged; a peer that
    /// sends nothing at all (not even the pong to the server's ping) for that
    /// long is closed.
    std::chrono::milliseconds streamIdleTimeout{std::chrono::seconds(30)};
    uint32_t streamMaxUnackedFrames = 2;       ///< 1 .. 64 (protocol/limits.h)
    uint32_t streamMaxFrameBytes = 64u << 20;  ///< payload cap of a frame
    /// Fault injection for resume tests and benches: after this many frames
    /// on one connection the server drops it without a close handshake, as a
    /// broken network would. 0 (the default) never drops.
    uint64_t dropStreamAfterFrames = 0;
};

}  // namespace mcvr::server
