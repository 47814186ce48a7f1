#pragma once
// One progressive image stream (GET /api/v1/volumes/{name}/render/stream):
// a multipart/x-mixed-replace response whose parts are the image of the
// request's view as its sample prefix grows, each a complete PNG, JPEG or
// EXR with its X-Samples and X-Estimated-RMSE part headers.
//
// The accumulation runs on a stream worker (ProgressiveProducer); each frame
// is made into a part there and posted to the connection's strand to be
// written. The stream ends at the request's budget (its `samples` count or
// Eq. 17) with the closing delimiter; a client that goes away or a shutdown
// cancels the worker at its next block.

#include <chrono>
#include <memory>
#include <string>

#include "server/net/connection_stream.h"
#include "server/net/http_context.h"
#include "server/net/json_error.h"
#include "server/render/progressive_producer.h"
#include "server/render/render_params.h"
#include "server/render/render_service.h"
#include "server/stream/rate_control.h"

namespace mcvr::server {

/// The boundary between the parts of a progressive stream.
inline constexpr const char* kFrameBoundary = "mcvr-frame";

class ProgressiveSession : public StoppableSession,
                           public std::enable_shared_from_this<ProgressiveSession> {
  public:
    struct StreamRequest {
        RenderParams params;
        ProgressiveStart start;  ///< the cloud and the budget
        std::string route, method, target, remote;
        unsigned version = 11;
        beast_http::fields crossOrigin;  ///< CORS headers for the stream's header or its refusal
    };

    /// Takes over `connection` (its socket and its place under the limits).
    ProgressiveSession(TakenConnection&& connection, HttpContext& context, RenderService& renders,
                       StreamRequest request);
    ~ProgressiveSession() override;

    /// Queues the accumulation on a stream worker (503 busy when none is free).
    void start();
    /// Cancels the accumulation and closes once the part being written is.
    void stop() override;

  private:
    using Clock = std::chrono::steady_clock;

    void run();
    std::shared_ptr<const std::string> part(const RenderedImage& image, bool last);

    // The strand's side.
    void write(std::shared_ptr<const std::string> bytes, uint64_t samples, bool last);
    void onWrite(boost::beast::error_code ec, size_t bytes, uint64_t samples, bool last);
    void fail(const HttpError& error);
    void watchPeer();
    void close(const std::string& reason, const std::string& detail = "");

    ConnectionStream stream_;
    ClientShares::Lease lease_;
    HttpContext& context_;
    RenderService& renders_;
    StreamRequest request_;
    Clock::time_point started_ = Clock::now();

    ProgressiveProducer producer_;

    // Strand only.
    RateControl rate_;
    std::string header_;  ///< the response header, sent before the first part
    int status_ = 200;
    uint64_t written_ = 0;  ///< parts written
    uint64_t bytes_ = 0;
    uint64_t samplesSent_ = 0;
    bool headerSent_ = false;
    bool writeInFlight_ = false;
    bool stopping_ = false;
    bool closed_ = false;
    char peerBytes_[512];
};

}  // namespace mcvr::server
