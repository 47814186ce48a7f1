#pragma once
// The WebSocket variant of the progressive image stream
// (GET /api/v1/volumes/{name}/render/ws, upgraded). The client sends a view
// as a JSON text message, an object of the render route's parameters
// ({"width": 256, "azimuth": 30, "mode": "shaded", "samples": "auto"};
// numbers or strings); the server answers each frame of it with a JSON text
// message ({"type": "frame", "view", "frame", "samples", "estimatedRmse",
// "last", "contentType", "bytes"}) followed by a binary message holding the
// encoded image. Views are numbered from 1 in the order they arrive. A new
// view cancels the one before at once: its worker stops at its next block
// and its frames not yet being written are dropped. A bad view gets
// {"type": "error", "view", "code", "message", "retryAfter"} and the
// connection stays open. A connection with no view in progress and nothing
// being sent for the idle timeout is closed (close code 1000, the reason
// says why): answering pings keeps it from no more than that.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/websocket/stream.hpp>

#include "protocol/density_query.h"
#include "server/catalogue/volume_catalogue.h"
#include "server/net/connection_stream.h"
#include "server/net/http_context.h"
#include "server/net/json_error.h"
#include "server/render/progressive_producer.h"
#include "server/render/render_service.h"
#include "server/stream/rate_control.h"

namespace mcvr::server {

class RenderSocketSession : public StoppableSession,
                            public std::enable_shared_from_this<RenderSocketSession> {
  public:
    /// A peer that sends nothing (not even the pong to the server's ping)
    /// for `idleTimeout` is closed, and so is one with no view in progress
    /// and nothing being sent for that long.
    RenderSocketSession(TakenConnection&& connection, HttpContext& context,
                        std::chrono::milliseconds idleTimeout, RenderService& renders,
                        CatalogueVolume volume, protocol::TransferLookup transfers);
    ~RenderSocketSession() override;

    /// Completes the upgrade `request` asked for, then reads views.
    void start(Request request);
    /// Cancels the view in progress and closes (going away).
    void stop() override;

  private:
    using Clock = std::chrono::steady_clock;

    /// A frame's two messages, written one after the other, or an error.
    struct Outgoing {
        std::shared_ptr<const std::string> text;
        std::shared_ptr<const RenderedImage> image;  ///< none for an error
        uint64_t view = 0;
    };

    void read();
    void onRead(boost::beast::error_code ec);
    void startView(const std::string& message);
    void runView(std::shared_ptr<ProgressiveProducer> producer, uint64_t view);
    void enqueueFrame(uint64_t view, std::shared_ptr<const RenderedImage> frame, bool last);
    /// An error for `view`; `endsView` when no more frames of it will come.
    void sendError(uint64_t view, const HttpError& error, bool endsView = true);
    void enqueue(Outgoing out);
    void writeNext();
    void onWrite(boost::beast::error_code ec, size_t bytes);
    void close(const std::string& reason);
    /// Starts the idle clock when nothing is in progress or being sent.
    void watchIdle();
    void onIdle(boost::beast::error_code ec);

    HttpContext& context_;
    const std::chrono::milliseconds idleTimeout_;
    RenderService& renders_;
    CatalogueVolume volume_;
    protocol::TransferLookup transfers_;  ///< what a view's tf names
    std::string remote_;
    ClientShares::Lease lease_;
    boost::beast::websocket::stream<ConnectionStream> ws_;
    boost::beast::flat_buffer buffer_;
    boost::asio::steady_timer idleTimer_;

    // Strand only.
    std::deque<Outgoing> queue_;
    bool writing_ = false;
    bool imageNext_ = false;  ///< the front's text is written, its image is next
    uint64_t views_ = 0;
    uint64_t viewFrames_ = 0;                        ///< frames of the current view so far
    std::shared_ptr<ProgressiveProducer> producer_;  ///< of the current view
    bool viewRunning_ = false;  ///< its last frame or its error is still to come
    RateControl rate_;
    uint64_t sent_ = 0;  ///< frames written, for the rate control
    bool closed_ = false;
    bool accepted_ = false, stopAfterAccept_ = false;  ///< a stop waits for the handshake
};

}  // namespace mcvr::server
