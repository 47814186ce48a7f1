#pragma once
// One HTTP/1.1 connection: read a request within the header and body limits
// and the timeouts, answer it through the router, write the response, and
// go round again while the client keeps the connection alive. It holds one
// request and one response at a time. Every error ends only this
// connection; the ones worth knowing (timeouts, limits, malformed requests)
// are counted by reason and logged. It knows no feature: a streaming route
// (a WebSocket upgrade, a progressive image stream) takes the connection
// over through the Takeover it answers with, and a deferred route (a
// render) answers later from another thread; the session waits for it
// without holding a network thread, then writes it. A counted route's
// request takes one of its client's request tokens first (429 without); a
// connection in the reserve (ClientShares) gets one request, for an exempt
// route only, and a short time to send it. On a TLS connection the
// handshake comes first, within the read timeout; a client that speaks
// plain HTTP to it is told so in plain HTTP and closed.

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/parser.hpp>

#include "protocol/api_error.h"
#include "server/net/connection_stream.h"
#include "server/net/http_context.h"
#include "server/net/router.h"

namespace mcvr::server {

class HttpSession : public StoppableSession, public std::enable_shared_from_this<HttpSession> {
  public:
    /// Serves `stream`, plain or TLS (its handshake still to be made).
    HttpSession(ConnectionStream&& stream, HttpContext& context, const Router& router,
                ClientShares::Lease lease);
    ~HttpSession() override;

    void start();
    /// Graceful stop: an idle connection closes now, a busy one after the
    /// response it is writing or waiting for. Safe from any thread.
    void stop() override;

    /// The 503 a connection over the limit gets before it is closed,
    /// written without waiting (a client that does not read it loses it);
    /// a TLS connection, which cannot be answered before its handshake, is
    /// only closed.
    static void refuse(boost::asio::ip::tcp::socket& socket, HttpMetrics& metrics, bool tls);

    /// A response being written (defined in the .cpp file).
    struct Outgoing;

  private:
    using Clock = std::chrono::steady_clock;

    bool reserved() const { return lease_.kind() == ClientShares::Kind::ExemptOnly; }
    /// The TLS handshake of a secure connection, within the read timeout.
    void handshake();
    void onHandshake(boost::beast::error_code ec, size_t used);
    /// Answers a plain HTTP request on a TLS connection, in plain HTTP, and closes.
    void refusePlain();
    void waitForRequest();
    void readRequest();
    void onRead(boost::beast::error_code ec);
    /// What a response's log line and metrics need of its request.
    struct Asked {
        std::string route, method, target;
        bool keepAlive = true;
        Clock::time_point start;
    };
    /// Writes the response to the request `asked` describes.
    void answer(Response&& response, const Asked& asked);
    /// Starts `work` for a deferred route; its response is written when it
    /// comes back to this session's executor.
    void defer(Deferred work, Asked asked);
    /// The answer to a request the shares refuse: a counted route on a
    /// reserve connection (503), or past the client's request rate (429).
    std::optional<Response> refusal(const Request& request, const Router::Match& match,
                                    Clock::time_point now);
    void reject(boost::beast::error_code ec);
    /// Answers `code` and closes: the bytes after a request refused
    /// unread are not trusted to start the next one.
    void refuseRequest(protocol::ApiError code, const std::string& message);
    void respond(Response&& response, const std::string& route, bool close);
    void writeSome();
    void onWrite(boost::beast::error_code ec, size_t bytes);
    void finishResponse();
    void close(const std::string& reason, const std::string& detail = "");

    HttpContext& context_;
    const Router& router_;
    ConnectionStream stream_;
    boost::beast::flat_buffer buffer_;
    std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
    std::unique_ptr<Outgoing> out_;
    std::string remote_;
    ClientShares::Lease lease_;
    /// Held while a deferred response is being made: the io_context must
    /// not run out of work before it comes back.
    std::optional<boost::asio::executor_work_guard<ConnectionStream::executor_type>> awaiting_;
    bool stopping_ = false;
    bool closed_ = false;
};

}  // namespace mcvr::server
