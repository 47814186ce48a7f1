#pragma once
// The client side of the stream protocol (protocol/README.md) for one
// view: hello, stream, then every frame checked, decoded, added to the
// ProgressiveView and acknowledged, until `done`. A dropped connection is
// resumed: the client reconnects and asks for the cloud (by id and by
// parameters) from the first sample it does not hold, so that no sample is
// counted twice and none is missed. A residual cloud's coarse frame comes
// before its first chunk, and in protocol version 4 the coarse grid's
// preview before that, whose blurred image the view shows until the grid
// is in; a stream resumed at sample 0 may bring them again, which is
// counted and otherwise changes nothing. A server that cannot be reached, speaks
// another protocol version or reports an error ends the session with an
// Error that says so.

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "client/progressive_view.h"
#include "client/received_chunks.h"
#include "client/stream_connection.h"
#include "client/stream_url.h"
#include "core/sampling/coarse_grid.h"
#include "protocol/protocol.h"

namespace mcvr::client {

struct StreamRequest {
    StreamUrl url;
    /// The bearer token of a volume the server guards (`serve --tokens`),
    /// sent with the WebSocket upgrade; empty for an unguarded volume.
    std::string token;
    /// For a secure URL: the CA certificates (PEM) the server's must chain
    /// to; empty for the system's store.
    std::string caFile;
    protocol::CloudParams cloud;  ///< volume and preprocessing parameters
    protocol::StopRule stop = protocol::SampleCountStop{protocol::kMaxSamples};
    /// When set, the client also stops on its own once its image's
    /// estimated RMS error is at most this many gray levels.
    std::optional<double> targetErrorGray;
    double targetIntervalMs = protocol::kDefaultTargetIntervalMs;
    uint32_t maxFrameBytes = protocol::kDefaultFramePayloadBytes;
    int maxReconnects = 8;  ///< in a row without a new sample
    std::chrono::milliseconds timeout{std::chrono::seconds(30)};
};

/// What the progress line shows.
struct StreamStatus {
    uint64_t samples = 0;
    uint64_t endSample = 0;  ///< where the stream ends under the stopping rule (0: unknown)
    uint64_t bytes = 0;      ///< binary frame bytes received, over every connection
    double seconds = 0.0;
    double rmsGray = 0.0;
    std::string phase;  ///< "connecting", "queued", "scan", "sample", "write", "streaming"
    double phaseFraction = 0.0;
};

/// When a frame arrived, for benches: seconds since run() began, and the
/// samples and bytes held once it was added.
struct FrameArrival {
    double seconds = 0.0;
    uint64_t samples = 0;
    uint64_t bytes = 0;
};

struct SessionResult {
    std::string cloud;  ///< the content hash
    uint64_t samples = 0;
    uint64_t bytes = 0;  ///< every frame's, the coarse frames' too
    double seconds = 0.0;
    uint64_t frames = 0;
    int reconnects = 0;
    /// The whole cloud's header once the stream has named it.
    std::optional<CloudHeader> header;
    /// Bytes of the coarse frames received (a residual cloud's), in `bytes` too.
    uint64_t coarseBytes = 0;
    /// Bytes of the preview frames received (a residual cloud's), in `bytes` too.
    uint64_t previewBytes = 0;
    protocol::DoneReason reason = protocol::DoneReason::EndOfCloud;
    /// From the first `stream` request sent to the first frame received:
    /// a round trip plus the frame's transfer once the cloud exists.
    double firstFrameSeconds = 0.0;
    std::vector<FrameArrival> arrivals;
};

class ViewSession {
  public:
    using OnStatus = std::function<void(const StreamStatus&)>;
    /// Notes for the user (a reconnect, an early stop), one line each.
    using OnNote = std::function<void(const std::string&)>;

    ViewSession(StreamRequest request, ProgressiveView& view, OnStatus onStatus = {},
                OnNote onNote = {});

    /// Also keeps every chunk received in `chunks` (for a window that draws
    /// other views), from the next frame on.
    void keepChunks(ReceivedChunks& chunks) { received_ = &chunks; }

    /// Streams until `done`. Throws Error: ConnectFailed when the server
    /// cannot be reached at first, protocol::ProtocolError for a version
    /// mismatch, a server error or a frame that breaks the contract.
    SessionResult run();

  private:
    using Clock = std::chrono::steady_clock;

    bool streamOnce(StreamConnection& connection);
    void greet(StreamConnection& connection);
    bool onText(const std::string& text);
    void onCloud(const protocol::CloudDescription& cloud);
    void onFrame(StreamConnection& connection, const std::vector<uint8_t>& bytes);
    CoarseGrid readCoarse(const protocol::FrameView& frame) const;
    CoarseGrid readPreview(const protocol::FrameView& frame) const;
    void onChunks(const protocol::FrameView& frame);
    void checkTarget(StreamConnection& connection);
    void retryAfter(const std::string& why);
    void status(const std::string& phase, double fraction = 0.0);

    StreamRequest request_;
    ProgressiveView& view_;
    OnStatus onStatus_;
    OnNote onNote_;
    std::optional<ChunkDecoder> decoder_;
    ReceivedChunks* received_ = nullptr;
    SessionResult result_;
    Clock::time_point start_ = Clock::now();
    std::optional<Clock::time_point> firstStreamSent_;
    uint64_t endSample_ = 0;
    uint64_t connectionBytes_ = 0;
    uint64_t samplesAtConnect_ = 0;
    int failuresInARow_ = 0;
    bool stopSent_ = false;
};

}  // namespace mcvr::client
