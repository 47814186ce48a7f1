#pragma once
// The cloud stream of one WebSocket connection (protocol/README.md, the
// server's side) as a state machine without I/O. Its adapter
// (StreamSession) tells it what happened: the upgrade done, a client's
// message, a write finished, the close handshake over, a transport failure,
// the time, the server stopping. It answers with the actions to perform in
// order: write this message, begin the close, drop the connection.
//
// Every rule of the exchange is here: hello first and the version, the
// message caps, the cloud resolved through the cache (progress while it is
// built), the first sample, frames sized by RateControl within the window
// of unacknowledged frames, pause, resume, set_stop, stop and done, the send
// queue's cap (a client that does not read its messages), the deadlines
// (hello, ack, write, and a connection with no stream running or its
// stream paused), the graceful stop, and the metrics and log lines.
// Whatever a client sends is answered in an `error` message when the
// connection still works; the errors about the connection close it after
// what is queued is written.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "protocol/protocol.h"
#include "server/net/http_metrics.h"
#include "server/net/server_log.h"
#include "server/stream/cloud_cursor.h"
#include "server/stream/rate_control.h"
#include "server/stream/send_queue.h"
#include "server/stream/stream_action.h"
#include "server/stream/stream_clouds.h"
#include "server/stream/stream_limits.h"
#include "server/stream/stream_metrics.h"
#include "server/stream/transport_failure.h"

namespace mcvr::server {

class StreamMachine {
  public:
    using Clock = std::chrono::steady_clock;

    /// What every stream of a server shares: limits, counters and the log.
    struct Shared {
        const StreamLimits& limits;
        std::chrono::milliseconds writeTimeout;  ///< the transport's (HttpLimits)
        uint64_t maxSamples;                     ///< the largest cloud a stream may have built
        StreamMetrics& metrics;
        HttpMetrics& connections;
        ServerLog& log;
    };

    /// How the adapter sets its transport up.
    struct Transport {
        std::chrono::milliseconds handshakeTimeout;  ///< for the upgrade's answer and the close
        std::chrono::milliseconds
            idleTimeout;   ///< a peer silent this long (pings unanswered) fails
        size_t readLimit;  ///< larger messages fail in the WebSocket layer (close code 1009)
        std::chrono::milliseconds tickInterval;  ///< how often onTick is wanted
        std::string serverName;                  ///< for the upgrade's Server field
    };

    /// Whether the credential the stream was opened with still opens its
    /// volume: a token taken out of the tokens file ends its streams too.
    using Admission = std::function<bool()>;

    /// The stream of `volume` for the client at `remote`, whose upgrade
    /// request came at `now`. `admitted`, when given, is asked about once a
    /// second; once it says no, the client gets a not_found error and the
    /// connection closes.
    StreamMachine(const Shared& shared, std::unique_ptr<StreamClouds> clouds, std::string volume,
                  std::string remote, Clock::time_point now, Admission admitted = {});
    ~StreamMachine();
    StreamMachine(const StreamMachine&) = delete;
    StreamMachine& operator=(const StreamMachine&) = delete;

    Transport transport() const;
    /// Dropped: the adapter wants to read, write and tick no more.
    bool closed() const { return closed_; }

    /// The upgrade's answer is written: messages may follow.
    StreamActions onAccepted(Clock::time_point now);
    /// A whole message from the client, text or binary.
    StreamActions onMessage(bool text, std::string_view message, Clock::time_point now);
    /// The write asked for last finished, `bytes` on the wire.
    StreamActions onWritten(uint64_t bytes, Clock::time_point now);
    /// The close handshake ended, cleanly or not.
    StreamActions onCloseDone(Clock::time_point now);
    StreamActions onFailed(const TransportFailure& failure, Clock::time_point now);
    /// The time; wanted every transport().tickInterval.
    StreamActions onTick(Clock::time_point now);
    /// The server is stopping: tell the client, then close.
    StreamActions onStop(Clock::time_point now);

  private:
    enum class Phase { Hello, Idle, Building, Streaming };
    /// The `stream` request being served, and what it has sent.
    struct ActiveStream;

    StreamActions take();
    void handle(std::string_view text);
    void handle(const protocol::Hello& m);
    void handle(const protocol::Stream& m);
    void handle(const protocol::Ack& m);
    void handle(const protocol::Pause& m);
    void handle(const protocol::Resume& m);
    void handle(const protocol::SetStop& m);
    void handle(const protocol::Stop& m);
    void requireStream(std::string_view type) const;
    void checkCloudParams(const protocol::CloudParams& p) const;
    protocol::CloudParams cacheParams(const protocol::CloudParams& p) const;

    void pollCloud();
    std::optional<std::string> readyHash();
    CloudStatus requestCloud(const protocol::CloudParams& params);
    void openCloud(const std::filesystem::path& path, const std::string& hash);
    void setEnd();
    void pump();
    uint64_t frameCap() const;
    void sendFrame();
    void sendCoarseFrame();
    void sendPreviewFrame();
    /// Queues the coarse or preview frame `message` (`what` it carries, for
    /// the error), or refuses it when it exceeds the frame cap.
    void queueSectionFrame(OutgoingMessage message, const char* what);
    /// Sends a frame cut for the next sequence number, under rate control.
    void queueFrame(std::shared_ptr<const OutgoingMessage> frame);
    void endStream(protocol::DoneReason reason);

    void send(const protocol::ServerMessage& message);
    void sendError(protocol::ErrorCode code, const std::string& message);
    void sayShuttingDown();
    void write();
    void countFrame(const OutgoingMessage& frame, uint64_t bytes);
    void closeAfterWrites(const std::string& reason, const std::string& detail);
    void finish(const std::string& reason, const std::string& detail);
    void fail(const TransportFailure& failure);
    void checkDeadlines();
    void checkAdmission();
    void checkIdle();
    void becomeIdle();
    bool unacked() const { return nextSequence_ > ackedThrough_; }

    Shared shared_;
    std::unique_ptr<StreamClouds> clouds_;
    const std::string volume_;
    const std::string remote_;
    const Clock::time_point opened_;
    const Admission admitted_;
    Clock::time_point admissionChecked_;
    Clock::time_point now_;  ///< of the event being handled
    StreamActions actions_;  ///< of the event being handled

    Phase phase_ = Phase::Hello;
    /// The version the connection speaks, from hello.
    int64_t protocol_ = protocol::kProtocolVersion;
    std::unique_ptr<ActiveStream> active_;
    std::unique_ptr<CloudCursor> cursor_;
    std::optional<RateControl> rate_;
    uint64_t nextSequence_ = 0, ackedThrough_ = 0;  ///< frames sent; frames acknowledged
    Clock::time_point lastAck_{};                   ///< or the first send after a quiet spell
    bool paused_ = false;
    Clock::time_point idleSince_{};  ///< when the stream ended or paused, or hello came

    SendQueue queue_;
    uint64_t framesWritten_ = 0;
    bool closing_ = false, closed_ = false;
    /// The upgrade's answer is written by the adapter: until it is, nothing
    /// else may be, so a stop waits for it (stopAfterAccept_).
    bool accepted_ = false, stopAfterAccept_ = false;
    std::string closeReason_, closeDetail_;
};

}  // namespace mcvr::server
