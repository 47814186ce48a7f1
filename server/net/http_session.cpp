#include "server/net/http_session.h"

#include <cmath>
#include <sstream>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/core/detect_ssl.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "server/net/json_error.h"
#include "server/net/metrics_text.h"
#include "server/net/policy/forwarded.h"
#include "server/net/transfer_coding.h"

namespace mcvr::server {
namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

/// A response being written, with what its log line and metrics need.
struct HttpSession::Outgoing {
    virtual ~Outgoing() = default;
    virtual void writeSome(ConnectionStream& stream,
                           std::function<void(beast::error_code, size_t)> done) = 0;
    virtual bool done() const = 0;

    std::string route;
    std::string method = "-", target = "-";
    int status = 0;
    bool close = false;
    std::string closeReason = "done";  ///< for the metrics once it is written
    std::string closeDetail;           ///< for the log, when worth logging
    uint64_t bytes = 0;
    Clock::time_point start = Clock::now();
};

namespace {

template <class Body>
struct OutgoingMessage final : HttpSession::Outgoing {
    explicit OutgoingMessage(beast_http::response<Body>&& m)
        : message(std::move(m)), serializer(message) {}

    void writeSome(ConnectionStream& stream,
                   std::function<void(beast::error_code, size_t)> done) override {
        beast_http::async_write_some(stream, serializer, std::move(done));
    }
    bool done() const override { return serializer.is_done(); }

    beast_http::response<Body> message;
    beast_http::response_serializer<Body> serializer;
};

std::string endpointText(const tcp::socket& socket) {
    beast::error_code ec;
    const auto ep = socket.remote_endpoint(ec);
    return ec ? "unknown" : ep.address().to_string() + ":" + std::to_string(ep.port());
}

/// Writes `response` without waiting, for a connection about to be closed:
/// a client that does not read it loses it.
void writeNow(tcp::socket& socket, const StringResponse& response) {
    std::ostringstream text;
    text << response;
    beast::error_code ec;
    socket.non_blocking(true, ec);
    net::write(socket, net::buffer(text.str()), ec);
}

}  // namespace

HttpSession::HttpSession(ConnectionStream&& stream, HttpContext& context, const Router& router,
                         ClientShares::Lease lease)
    : context_(context),
      router_(router),
      stream_(std::move(stream)),
      // The parser stops at its own limits first; this cap only bounds the
      // bytes of pipelined requests that may sit behind the current one.
      buffer_(context.limits.headerLimit + context.limits.bodyLimit + 8192),
      remote_(endpointText(stream_.socket())),
      lease_(std::move(lease)) {
    ++context_.metrics.connectionsOpen;
    ++context_.metrics.connectionsTotal;
}

HttpSession::~HttpSession() {
    --context_.metrics.connectionsOpen;
}

void HttpSession::start() {
    net::dispatch(stream_.get_executor(),
                  beast::bind_front_handler(
                      stream_.secure() ? &HttpSession::handshake : &HttpSession::waitForRequest,
                      shared_from_this()));
}

void HttpSession::stop() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
        self->stopping_ = true;
        // A pending read ends with operation_aborted and closes; a write in
        // progress finishes first and closes in finishResponse().
        if (!self->out_ && !self->awaiting_) self->close("shutdown");
    });
}

void HttpSession::refuse(tcp::socket& socket, HttpMetrics& metrics, bool tls) {
    if (!tls)
        writeNow(socket, errorResponse(ApiError::TooManyConnections,
                                       "the server has reached its connection limit, or this "
                                       "client its share of connections: close some or try "
                                       "again shortly",
                                       11, false));
    beast::error_code ec;
    socket.shutdown(tcp::socket::shutdown_both, ec);
    socket.close(ec);
    metrics.connectionClosed("limit");
}

void HttpSession::handshake() {
    if (stopping_) return close("shutdown");
    stream_.expires_after(reserved() ? context_.limits.reserveTimeout
                                     : context_.limits.readTimeout);
    // The first bytes say whether the client speaks TLS at all; they stay
    // in the buffer for the handshake to read.
    beast::async_detect_ssl(stream_.next_layer(), buffer_,
                            [self = shared_from_this()](beast::error_code ec, bool tls) {
                                if (ec) return self->onHandshake(ec, 0);
                                if (!tls) return self->refusePlain();
                                self->stream_.tls().async_handshake(
                                    net::ssl::stream_base::server, self->buffer_.data(),
                                    beast::bind_front_handler(&HttpSession::onHandshake, self));
                            });
}

void HttpSession::onHandshake(beast::error_code ec, size_t used) {
    if (!ec) {
        buffer_.consume(used);
        return waitForRequest();
    }
    if (ec == net::error::eof || ec == net::error::connection_reset) return close("client");
    if (ec == net::error::operation_aborted) return close("shutdown");
    if (ec == beast::error::timeout)
        return close("timeout", "the TLS handshake did not finish within the read timeout");
    close("tls_handshake", "the TLS handshake failed: " + ec.message());
}

void HttpSession::refusePlain() {
    writeNow(stream_.socket(),
             errorResponse(ApiError::BadRequest,
                           "this port speaks HTTPS only: ask for the same URL with https:// "
                           "(or wss:// for a WebSocket)",
                           11, false));
    buffer_.consume(buffer_.size());
    close("tls_required", "a plain HTTP request came to the HTTPS port");
}

void HttpSession::waitForRequest() {
    if (stopping_) return close("shutdown");
    if (buffer_.size() > 0) return readRequest();  // a pipelined request is already here
    // The idle timeout covers the wait for the first byte; the read timeout
    // then covers the whole request. A reserve connection has the reserve's
    // short time for both.
    stream_.expires_after(reserved() ? context_.limits.reserveTimeout
                                     : context_.limits.idleTimeout);
    stream_.async_read_some(
        buffer_.prepare(std::min<size_t>(4096, buffer_.max_size() - buffer_.size())),
        [self = shared_from_this()](beast::error_code ec, size_t n) {
            if (ec) return self->onRead(ec);
            self->buffer_.commit(n);
            self->readRequest();
        });
}

void HttpSession::readRequest() {
    parser_.emplace();
    parser_->header_limit(context_.limits.headerLimit);
    parser_->body_limit(context_.limits.bodyLimit);
    if (!reserved()) stream_.expires_after(context_.limits.readTimeout);
    beast_http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, size_t) { self->onRead(ec); });
}

void HttpSession::onRead(beast::error_code ec) {
    if (ec) return reject(ec);
    Request request = parser_->release();
    parser_.reset();
    try {
        checkTransferCoding(request);
    } catch (const HttpError& e) {
        return refuseRequest(e.code(), e.what());
    }
    const auto start = Clock::now();
    const Router::Match match = router_.find(request.target());
    Asked asked{match.route, std::string(request.method_string()), std::string(request.target()),
                request.keep_alive() && !reserved(), start};
    if (auto refused = refusal(request, match, start)) {
        if (request.method() == beast_http::verb::head) refused = headOnly(std::move(*refused));
        return answer(std::move(*refused), asked);
    }
    Router::Result result = router_.dispatch(request, stream_.secure());
    if (result.takeover) {
        if (stopping_) {
            result.response = errorResponse(ApiError::ShuttingDown, "the server is shutting down",
                                            request.version(), false);
        } else {
            // The connection is the route's from here: this session ends
            // without closing it (closed_ keeps close() from touching it).
            closed_ = true;
            return result.takeover({std::move(stream_), remote_, std::move(lease_)});
        }
    }
    if (result.deferred) return defer(std::move(result.deferred), std::move(asked));
    answer(std::move(result.response), asked);
}

std::optional<Response> HttpSession::refusal(const Request& request, const Router::Match& match,
                                             Clock::time_point now) {
    try {
        const auto host = request[beast_http::field::host];
        context_.hosts.checkHost(host);
        if (boost::beast::websocket::is_upgrade(request))
            context_.hosts.checkOrigin(request[beast_http::field::origin], host);
    } catch (const HttpError& e) {
        return errorResponse(e, request.version(), request.keep_alive());
    }
    if (match.shares == ShareRule::Exempt) return std::nullopt;
    if (reserved())
        return errorResponse(ApiError::TooManyConnections,
                             "the server's connection limit, or this client's share of " +
                                 std::to_string(context_.limits.clientConnections) +
                                 " connections, is reached: this connection answers only "
                                 "/healthz and /metrics; close others or try again shortly",
                             request.version(), false);
    if (context_.shares.trustsProxy() && !lease_.follow(forwardedFor(request)))
        return errorResponse(ApiError::TooManyConnections,
                             "this client's share of " +
                                 std::to_string(context_.limits.clientConnections) +
                                 " connections through the proxy is reached: close others or "
                                 "try again shortly",
                             request.version(), false);
    double wait = 0.0;
    if (lease_.takeRequest(now, &wait)) return std::nullopt;
    StringResponse res = errorResponse(
        ApiError::TooManyRequests,
        "more than this client's share of " + metricNumber(context_.limits.clientRequestRate) +
            " requests a second (bursts of " + metricNumber(context_.limits.clientRequestBurst) +
            "): slow down and retry after the Retry-After seconds",
        request.version(), request.keep_alive());
    res.set(beast_http::field::retry_after, std::to_string(std::max(1, int(std::ceil(wait)))));
    return res;
}

void HttpSession::answer(Response&& response, const Asked& asked) {
    const bool close = stopping_ || !asked.keepAlive;
    if (close) std::visit([](auto& r) { r.keep_alive(false); }, response);
    respond(std::move(response), asked.route, close);
    out_->method = asked.method;
    out_->target = asked.target;
    out_->start = asked.start;
    writeSome();
}

void HttpSession::defer(Deferred work, Asked asked) {
    awaiting_.emplace(stream_.get_executor());
    work([self = shared_from_this(), asked = std::move(asked)](Response&& response) {
        // Off the network thread: the response moves to the session's strand.
        auto made = std::make_shared<Response>(std::move(response));
        net::post(self->stream_.get_executor(), [self, made, asked] {
            self->awaiting_.reset();
            if (!self->closed_) self->answer(std::move(*made), asked);
        });
    });
}

void HttpSession::reject(beast::error_code ec) {
    using beast_http::error;
    if (ec == error::end_of_stream || ec == net::error::eof || ec == net::error::connection_reset)
        return close("client");
    if (ec == net::error::operation_aborted) return close("shutdown");
    if (ec == beast::error::timeout)
        return close("timeout", parser_ ? "the request did not arrive within the read timeout"
                                        : "no request within the idle timeout");
    if (ec.category() != beast_http::make_error_code(error::bad_method).category())
        return close("error", ec.message());
    ApiError code = ApiError::BadRequest;
    std::string message = "malformed request: " + ec.message();
    if (ec == error::header_limit || ec == error::buffer_overflow) {
        code = ApiError::HeaderTooLarge;
        message = "the request header is larger than this server's limit of " +
                  std::to_string(context_.limits.headerLimit) + " bytes";
    } else if (ec == error::body_limit) {
        code = ApiError::BodyTooLarge;
        message = "the request body is larger than this server's limit of " +
                  std::to_string(context_.limits.bodyLimit) + " bytes";
    }
    refuseRequest(code, message);
}

void HttpSession::refuseRequest(ApiError code, const std::string& message) {
    parser_.reset();
    buffer_.consume(buffer_.size());  // what follows a bad request cannot be trusted
    respond(errorResponse(code, message, 11, false), "malformed", true);
    out_->closeReason = std::string(protocol::apiErrorName(code));
    out_->closeDetail = message;
    writeSome();
}

void HttpSession::respond(Response&& response, const std::string& route, bool close) {
    const int status = static_cast<int>(responseStatus(response));
    out_ = std::visit(
        [](auto&& r) -> std::unique_ptr<Outgoing> {
            using Body = typename std::decay_t<decltype(r)>::body_type;
            return std::make_unique<OutgoingMessage<Body>>(std::move(r));
        },
        std::move(response));
    out_->route = route;
    out_->status = status;
    out_->close = close;
}

void HttpSession::writeSome() {
    stream_.expires_after(context_.limits.writeTimeout);
    out_->writeSome(stream_, [self = shared_from_this()](beast::error_code ec, size_t n) {
        self->onWrite(ec, n);
    });
}

void HttpSession::onWrite(beast::error_code ec, size_t bytes) {
    out_->bytes += bytes;
    context_.metrics.bytesSent += bytes;
    if (ec) {
        context_.log.request(remote_, out_->method, out_->target, out_->status, out_->bytes,
                             std::chrono::duration<double>(Clock::now() - out_->start).count());
        const bool timeout = ec == beast::error::timeout;
        out_.reset();
        return close(timeout ? "timeout" : "client",
                     timeout ? "the client stopped reading its response" : ec.message());
    }
    if (!out_->done()) return writeSome();
    finishResponse();
}

void HttpSession::finishResponse() {
    const double seconds = std::chrono::duration<double>(Clock::now() - out_->start).count();
    context_.log.request(remote_, out_->method, out_->target, out_->status, out_->bytes, seconds);
    context_.metrics.request(out_->route, out_->status, seconds);
    const std::unique_ptr<Outgoing> done = std::move(out_);
    if (done->close) return close(stopping_ ? "shutdown" : done->closeReason, done->closeDetail);
    waitForRequest();
}

void HttpSession::close(const std::string& reason, const std::string& detail) {
    if (closed_) return;
    closed_ = true;
    // Counted and logged before the client can see the connection end.
    context_.metrics.connectionClosed(reason);
    if (!detail.empty())
        context_.log.event("connection",
                           {{"remote", remote_}, {"closed", reason}, {"why", detail}});
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.close();
}

}  // namespace mcvr::server
