#pragma once
// One WebSocket stream connection (/api/v1/volumes/{name}/stream): the
// exchange of protocol/README.md from the server's side. It answers
// `hello`, resolves a `stream` request to a cloud of the cache (building it,
// with `progress` messages, when it is not there yet), then sends whole
// chunks of the cloud file in frames sized by its RateControl, at most
// streamMaxUnackedFrames unacknowledged, until the stopping rule or the end
// of the cloud. Pause, resume, set_stop and stop are honoured at any time.
//
// Everything runs on the connection's strand. One write is in flight at a
// time, behind a short queue (the unacknowledged frames and a few control
// messages); a client that lets the queue grow past its cap, sends a
// malformed or oversized message, or falls silent is told why in an `error`
// message where the connection still works, and closed.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket/stream.hpp>

#include "protocol/protocol.h"
#include "core/cloud/chunk_file.h"
#include "server/catalogue/volume_catalogue.h"
#include "server/net/http_message.h"
#include "server/stream/rate_control.h"
#include "server/stream/stream_context.h"

namespace mcvr::server {

class StreamSession : public StoppableSession, public std::enable_shared_from_this<StreamSession> {
  public:
    /// Takes over the connection of an HTTP session whose request is the
    /// upgrade to the stream of `volume`.
    StreamSession(boost::beast::tcp_stream&& stream, StreamContext& context, CatalogueVolume volume,
                  std::string remote);
    ~StreamSession() override;

    /// Answers the upgrade request and starts the exchange.
    void start(Request request);
    /// Graceful stop: frames already queued are written, then an
    /// `error` "shutting_down" and the close. Safe from any thread.
    void stop() override;

  private:
    using Clock = std::chrono::steady_clock;
    enum class Phase { Hello, Idle, Building, Streaming };
    struct Outgoing;
    /// The `stream` request being served, and what it has sent.
    struct ActiveStream;

    void onAccept(boost::beast::error_code ec);
    /// Tells the client the server is stopping; the connection then closes.
    void sayShuttingDown();
    void read();
    void onRead(boost::beast::error_code ec, size_t bytes);
    void handle(const std::string& text);
    void handle(const protocol::Hello& m);
    void handle(const protocol::Stream& m);
    void handle(const protocol::Ack& m);
    void handle(const protocol::Pause& m);
    void handle(const protocol::Resume& m);
    void handle(const protocol::SetStop& m);
    void handle(const protocol::Stop& m);
    void requireStream(std::string_view type) const;

    void pollCloud();
    std::optional<std::string> readyHash();
    void openCloud(const std::filesystem::path& path, const std::string& hash);
    void progress(const std::string& phase, double fraction);
    void setEnd();
    void pump();
    void sendFrame();
    uint64_t chunksForNextFrame() const;
    void endStream(protocol::DoneReason reason);

    void send(const protocol::ServerMessage& message);
    void sendError(protocol::ErrorCode code, const std::string& message);
    void dropUnwritten();
    void write();
    void onWrite(boost::beast::error_code ec, size_t bytes);
    void closeHandshake();
    void closeAfterWrites(const std::string& reason, const std::string& detail);
    void fail(boost::beast::error_code ec, const char* what);
    void finish(const std::string& reason, const std::string& detail);
    void tick();
    void checkDeadlines();

    StreamContext& context_;
    const CatalogueVolume volume_;
    const std::string remote_;
    boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
    boost::beast::flat_buffer buffer_;
    boost::asio::steady_timer timer_;

    Phase phase_ = Phase::Hello;
    /// The version the connection speaks, from hello.
    int64_t protocol_ = protocol::kProtocolVersion;
    const Clock::time_point opened_ = Clock::now();
    std::unique_ptr<ActiveStream> active_;
    std::unique_ptr<ChunkFile> file_;
    std::optional<RateControl> rate_;
    uint64_t nextChunk_ = 0, endChunk_ = 0;
    uint64_t nextSequence_ = 0, ackedThrough_ = 0;  ///< frames sent; frames acknowledged
    Clock::time_point lastAck_{};                   ///< or the first send after a quiet spell
    bool paused_ = false;

    std::deque<Outgoing> queue_;
    bool writing_ = false;
    Clock::time_point writeStart_{};
    uint64_t framesWritten_ = 0;
    uint64_t queuedFrameBytes_ =
        0;  ///< frame bytes in queue_, counted in the metrics until written
    bool closing_ = false, closed_ = false;
    /// The handshake's response is written by async_accept: until it is,
    /// nothing else may write, so a stop waits for it (stopAfterAccept_).
    bool accepted_ = false, stopAfterAccept_ = false;
    std::string closeReason_, closeDetail_;
};

}  // namespace mcvr::server
