#include "server/render/render_socket_session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/buffers_to_string.hpp>

#include "protocol/parameter_error.h"
#include "protocol/view_messages.h"
#include "server/net/metrics_text.h"
#include "server/render/render_params.h"

namespace mcvr::server {
namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;

RenderSocketSession::RenderSocketSession(TakenConnection&& connection, HttpContext& context,
                                         std::chrono::milliseconds idleTimeout,
                                         RenderService& renders, CatalogueVolume volume,
                                         protocol::TransferLookup transfers)
    : context_(context),
      idleTimeout_(idleTimeout),
      renders_(renders),
      volume_(std::move(volume)),
      transfers_(std::move(transfers)),
      remote_(std::move(connection.remote)),
      lease_(std::move(connection.lease)),
      ws_(std::move(connection.stream)),
      idleTimer_(ws_.get_executor()),
      rate_(double(renders.limits().frameInterval.count())) {
    ++context_.metrics.connectionsOpen;
}

RenderSocketSession::~RenderSocketSession() {
    --context_.metrics.connectionsOpen;
}

void RenderSocketSession::start(Request request) {
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(
        websocket::stream_base::timeout{context_.limits.writeTimeout, idleTimeout_, true});
    ws_.read_message_max(protocol::kMaxViewMessageBytes);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
        if (ec) return self->close("bad_request");
        self->accepted_ = true;
        if (self->stopAfterAccept_) return self->close("shutdown");
        self->watchIdle();
        self->read();
    });
}

void RenderSocketSession::stop() {
    net::dispatch(ws_.get_executor(), [self = shared_from_this()] {
        if (self->closed_) return;
        // The handshake's response is still being written: a close frame
        // now would be a second write at once.
        if (!self->accepted_) {
            self->stopAfterAccept_ = true;
            return;
        }
        self->close("shutdown");
    });
}

void RenderSocketSession::read() {
    ws_.async_read(buffer_,
                   [self = shared_from_this()](beast::error_code ec, size_t) { self->onRead(ec); });
}

void RenderSocketSession::onRead(beast::error_code ec) {
    if (ec) return close(ec == websocket::error::closed ? "done" : "client");
    const std::string message = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (ws_.got_text())
        startView(message);
    else
        sendError(views_,
                  HttpError(ApiError::BadMessage, "a view is a JSON text message, not binary"),
                  false);
    read();
}

void RenderSocketSession::startView(const std::string& message) {
    const uint64_t view = ++views_;
    viewFrames_ = 0;
    viewRunning_ = true;
    // The view before is over: its worker stops at its next block, and its
    // frames not yet begun are never written.
    if (producer_) producer_->cancel();
    producer_.reset();
    const bool frontBusy = writing_ || imageNext_;
    for (auto it = queue_.begin(); it != queue_.end();)
        it = (it == queue_.begin() && frontBusy) ? std::next(it) : queue_.erase(it);
    try {
        const RenderParams params = parseRenderParams(protocol::parseViewMessage(message), "",
                                                      renders_.limits(), transfers_);
        const ProgressiveStart start = renders_.startProgressive(volume_, params);
        std::weak_ptr<RenderSocketSession> weak = weak_from_this();
        producer_ = std::make_shared<ProgressiveProducer>(
            renders_, params, start,
            [weak, view](std::shared_ptr<const RenderedImage> frame, bool last) {
                if (auto self = weak.lock())
                    net::post(self->ws_.get_executor(),
                              [self, view, frame, last] { self->enqueueFrame(view, frame, last); });
            });
        auto producer = producer_;
        if (!renders_.submitProgressive(
                [self = shared_from_this(), producer, view] { self->runView(producer, view); })) {
            HttpError busy(ApiError::Busy,
                           "every progressive stream worker is taken and the queue is full: "
                           "send the view again shortly");
            busy.retryAfter = 1;
            sendError(view, busy);
        }
    } catch (const HttpError& e) {
        sendError(view, e);
    } catch (const protocol::ApiFailure& e) {
        sendError(view, HttpError(e.code(), e.what()));
    } catch (const protocol::ParameterError& e) {
        sendError(view, HttpError(ApiError::BadParameter, e.what()));
    } catch (const ArgumentError& e) {
        sendError(view, HttpError(ApiError::BadParameter, e.what()));
    }
}

// On a stream worker.
void RenderSocketSession::runView(std::shared_ptr<ProgressiveProducer> producer, uint64_t view) {
    try {
        producer->run(std::chrono::steady_clock::now() + renders_.limits().deadline);
    } catch (const HttpError& e) {
        net::post(ws_.get_executor(),
                  [self = shared_from_this(), view, e] { self->sendError(view, e); });
    } catch (const std::exception& e) {
        const HttpError internal(ApiError::Internal, std::string("internal error: ") + e.what());
        net::post(ws_.get_executor(),
                  [self = shared_from_this(), view, internal] { self->sendError(view, internal); });
    }
}

void RenderSocketSession::enqueueFrame(uint64_t view, std::shared_ptr<const RenderedImage> frame,
                                       bool last) {
    if (closed_ || view != views_) return;  // a frame of a view replaced since
    if (last) viewRunning_ = false;
    const protocol::ViewFrame message{
        view, ++viewFrames_,    frame->samples,     frame->estimatedRms,
        last, frame->mediaType, frame->bytes.size()};
    enqueue({std::make_shared<const std::string>(protocol::serialize(message)), std::move(frame),
             view});
}

void RenderSocketSession::sendError(uint64_t view, const HttpError& error, bool endsView) {
    if (closed_ || view != views_) return;
    if (endsView) viewRunning_ = false;
    const protocol::ViewError message{view, error.code(), error.what(), error.retryAfter};
    enqueue({std::make_shared<const std::string>(protocol::serialize(message)), nullptr, view});
}

void RenderSocketSession::enqueue(Outgoing out) {
    queue_.push_back(std::move(out));
    writeNext();
}

void RenderSocketSession::writeNext() {
    if (writing_ || closed_ || queue_.empty()) return;
    writing_ = true;
    const Outgoing& front = queue_.front();
    auto done = [self = shared_from_this()](beast::error_code ec, size_t n) {
        self->onWrite(ec, n);
    };
    if (imageNext_) {
        ws_.binary(true);
        return ws_.async_write(net::buffer(front.image->bytes), std::move(done));
    }
    if (front.image)
        rate_.sent(sent_, front.text->size() + front.image->bytes.size(), Clock::now());
    ws_.text(true);
    ws_.async_write(net::buffer(*front.text), std::move(done));
}

void RenderSocketSession::onWrite(beast::error_code ec, size_t) {
    writing_ = false;
    if (closed_) return queue_.clear();  // closed while this write was in flight
    if (ec) return close(ec == beast::error::timeout ? "timeout" : "client");
    const Outgoing& front = queue_.front();
    if (front.image && !imageNext_) {
        imageNext_ = true;
        return writeNext();
    }
    imageNext_ = false;
    if (front.image) {
        rate_.acked(sent_++, Clock::now());
        const double bytes = double(front.text->size() + front.image->bytes.size());
        if (front.view == views_ && producer_)
            producer_->written(rate_.goodput() > 0 ? bytes / rate_.goodput() : 0.0);
    }
    queue_.pop_front();
    writeNext();
    watchIdle();
}

void RenderSocketSession::watchIdle() {
    if (closed_ || viewRunning_ || writing_ || !queue_.empty()) return;
    idleTimer_.expires_after(idleTimeout_);
    idleTimer_.async_wait([self = shared_from_this()](beast::error_code ec) { self->onIdle(ec); });
}

// A view asked for since cancels nothing here: the timer only fires into a
// session that is still idle, else it is set again once the session is.
void RenderSocketSession::onIdle(beast::error_code ec) {
    if (ec || closed_ || viewRunning_ || writing_ || !queue_.empty()) return;
    const std::string why = "no view asked for within " +
                            metricNumber(double(idleTimeout_.count()) / 1000.0) +
                            " s: connect again to ask for one";
    closed_ = true;
    context_.metrics.connectionClosed("timeout");
    context_.log.event("connection", {{"remote", remote_}, {"closed", "timeout"}, {"why", why}});
    ws_.async_close(websocket::close_reason(websocket::close_code::normal, "idle timeout: " + why),
                    [self = shared_from_this()](beast::error_code) {});
}

void RenderSocketSession::close(const std::string& reason) {
    if (closed_) return;
    closed_ = true;
    idleTimer_.cancel();
    if (producer_) producer_->cancel();
    producer_.reset();
    // A write in flight still reads the front's buffers (a close waits for
    // it): the front goes when that write completes.
    if (writing_)
        queue_.erase(std::next(queue_.begin()), queue_.end());
    else
        queue_.clear();
    context_.metrics.connectionClosed(reason);
    if (reason == "shutdown")
        ws_.async_close(websocket::close_code::going_away,
                        [self = shared_from_this()](beast::error_code) {});
    else
        beast::get_lowest_layer(ws_).close();
}

}  // namespace mcvr::server
