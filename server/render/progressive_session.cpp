#include "server/render/progressive_session.h"

#include <algorithm>
#include <array>
#include <sstream>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/http/write.hpp>

namespace mcvr::server {
namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

std::string streamHeader(unsigned version, const beast_http::fields& crossOrigin) {
    std::string h = version == 10 ? "HTTP/1.0 200 OK\r\n" : "HTTP/1.1 200 OK\r\n";
    h += "Server: mcvr-server\r\n";
    for (const auto& field : crossOrigin)
        h.append(field.name_string()).append(": ").append(field.value()).append("\r\n");
    h +=
        std::string("Content-Type: multipart/x-mixed-replace; boundary=") + kFrameBoundary + "\r\n";
    // Every frame is new: nothing may be cached, and proxies must not hold
    // parts back to buffer the response.
    h += "Cache-Control: no-store\r\nX-Accel-Buffering: no\r\n";
    h += "Connection: close\r\n\r\n";
    // The first delimiter: each part then ends with the next one, so a
    // reader can show a part as soon as its bytes are in.
    h += std::string("--") + kFrameBoundary + "\r\n";
    return h;
}

}  // namespace

ProgressiveSession::ProgressiveSession(TakenConnection&& connection, HttpContext& context,
                                       RenderService& renders, StreamRequest request)
    : stream_(std::move(connection.stream)),
      lease_(std::move(connection.lease)),
      context_(context),
      renders_(renders),
      request_(std::move(request)),
      producer_(renders, request_.params, request_.start,
                [this](std::shared_ptr<const RenderedImage> frame, bool last) {
                    // On the worker: the part is made there, written on the strand.
                    net::post(
                        stream_.get_executor(),
                        [self = shared_from_this(), bytes = part(*frame, last),
                         samples = frame->samples, last] { self->write(bytes, samples, last); });
                }),
      rate_(double(renders.limits().frameInterval.count())),
      header_(streamHeader(request_.version, request_.crossOrigin)) {
    ++context_.metrics.connectionsOpen;
}

ProgressiveSession::~ProgressiveSession() {
    --context_.metrics.connectionsOpen;
}

void ProgressiveSession::start() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
        self->watchPeer();
        if (self->renders_.submitProgressive([self] { self->run(); })) return;
        HttpError busy(ApiError::Busy,
                       "every progressive stream worker is taken and the queue is full: "
                       "try again shortly");
        busy.retryAfter = 1;
        self->fail(busy);
    });
}

void ProgressiveSession::stop() {
    producer_.cancel();
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
        self->stopping_ = true;
        if (!self->writeInFlight_) self->close("shutdown");
    });
}

// ---- the worker ----

void ProgressiveSession::run() {
    try {
        producer_.run(started_ + renders_.limits().deadline);
    } catch (const HttpError& e) {
        net::post(stream_.get_executor(), [self = shared_from_this(), e] { self->fail(e); });
    } catch (const std::exception& e) {
        const HttpError internal(ApiError::Internal, std::string("internal error: ") + e.what());
        net::post(stream_.get_executor(),
                  [self = shared_from_this(), internal] { self->fail(internal); });
    }
}

std::shared_ptr<const std::string> ProgressiveSession::part(const RenderedImage& image, bool last) {
    std::string s = "Content-Type: " + image.mediaType + "\r\n";
    s += "Content-Length: " + std::to_string(image.bytes.size()) + "\r\n";
    s += "X-Samples: " + std::to_string(image.samples) + "\r\n";
    s += "X-Estimated-RMSE: " + rmseHeaderValue(image.estimatedRms) + "\r\n\r\n";
    s += image.bytes;
    s += std::string("\r\n--") + kFrameBoundary + (last ? "--\r\n" : "\r\n");
    return std::make_shared<const std::string>(std::move(s));
}

// ---- the strand ----

void ProgressiveSession::write(std::shared_ptr<const std::string> bytes, uint64_t samples,
                               bool last) {
    if (closed_) return;
    std::array<net::const_buffer, 2> buffers{net::buffer(header_, headerSent_ ? 0 : header_.size()),
                                             net::buffer(*bytes)};
    headerSent_ = true;
    writeInFlight_ = true;
    rate_.sent(written_, net::buffer_size(buffers), Clock::now());
    stream_.expires_after(context_.limits.writeTimeout);
    net::async_write(stream_, buffers,
                     [self = shared_from_this(), bytes, samples, last](
                         beast::error_code ec, size_t n) { self->onWrite(ec, n, samples, last); });
}

void ProgressiveSession::onWrite(beast::error_code ec, size_t bytes, uint64_t samples, bool last) {
    writeInFlight_ = false;
    bytes_ += bytes;
    context_.metrics.bytesSent += bytes;
    if (ec) {
        const bool timeout = ec == beast::error::timeout;
        return close(timeout ? "timeout" : "client",
                     timeout ? "the client stopped reading its stream" : ec.message());
    }
    rate_.acked(written_, Clock::now());
    ++written_;
    samplesSent_ = samples;
    producer_.written(rate_.goodput() > 0 ? double(bytes) / rate_.goodput() : 0.0);
    if (last) return close("done");
    if (stopping_) close("shutdown");
}

void ProgressiveSession::fail(const HttpError& error) {
    if (closed_) return;
    if (headerSent_) return close("error", error.what());
    // Nothing of the stream went out yet: the client gets the error as a
    // plain response, as the render route would answer it.
    StringResponse refusal = errorResponse(error, request_.version, false);
    for (const auto& field : request_.crossOrigin) refusal.set(field.name_string(), field.value());
    std::ostringstream text;
    text << refusal;
    status_ = int(error.status());
    headerSent_ = true;
    write(std::make_shared<const std::string>(text.str()), 0, true);
}

// A pending wait on the socket notices the client closing (or resetting)
// the connection at once, even while no part is being written: the worker
// is cancelled then, not at the next write. Bytes the client sends are read
// and ignored (over TLS, records the stream's writes do not depend on, as
// renegotiation is off): the connection ends with the stream. The read never
// blocks: a readiness that has gone by the time it runs (readiness is a
// hint, not a promise) would otherwise hold a network thread, and with it
// every write of the streams it serves, until the client sent more.
void ProgressiveSession::watchPeer() {
    stream_.socket().async_wait(
        tcp::socket::wait_read, [self = shared_from_this()](beast::error_code ec) {
            if (self->closed_ || ec) return;
            beast::error_code rec;
            auto& socket = self->stream_.socket();
            socket.non_blocking(true, rec);
            const size_t n = rec ? 0 : socket.read_some(net::buffer(self->peerBytes_), rec);
            if (rec == net::error::would_block || rec == net::error::try_again)
                return self->watchPeer();
            if (rec || n == 0) return self->close("client", "the client closed its stream");
            self->watchPeer();
        });
}

void ProgressiveSession::close(const std::string& reason, const std::string& detail) {
    if (closed_) return;
    closed_ = true;
    producer_.cancel();
    const double seconds = std::chrono::duration<double>(Clock::now() - started_).count();
    context_.metrics.connectionClosed(reason);
    context_.metrics.request(request_.route, status_, seconds);
    context_.log.request(request_.remote, request_.method, request_.target, status_, bytes_,
                         seconds);
    context_.log.event("progressive_done", {{"remote", request_.remote},
                                            {"reason", reason},
                                            {"frames", written_},
                                            {"samples", samplesSent_},
                                            {"budget", request_.start.samples},
                                            {"bytes", bytes_},
                                            {"seconds", seconds}});
    if (!detail.empty() && reason != "done")
        context_.log.event("connection",
                           {{"remote", request_.remote}, {"closed", reason}, {"why", detail}});
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.close();
}

}  // namespace mcvr::server
