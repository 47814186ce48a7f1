#pragma once
// One WebSocket stream connection (/api/v1/volumes/{name}/stream): the
// Beast adapter of a StreamMachine. It reads whole messages, writes one
// message at a time, runs the close handshake and a timer, hands the
// machine each of those events and performs the actions it returns. It
// holds no rule of the exchange: what to send, when to close and why are
// the machine's.
//
// Everything runs on the connection's executor (one strand per
// connection). NextLayer is ConnectionStream (plain or TLS) on the server
// and beast::test::stream in the tests, which inject failures at every step.

#include <array>
#include <chrono>
#include <memory>
#include <type_traits>
#include <utility>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/stream_traits.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <boost/beast/websocket/stream.hpp>

#include "server/net/connection_stream.h"
#include "server/net/http_message.h"
#include "server/net/policy/client_shares.h"
#include "server/net/session_registry.h"
#include "server/stream/stream_machine.h"

namespace mcvr::server {

/// The machine's terms for a failed transport operation.
TransportFailure failureOf(const boost::beast::error_code& ec,
                           TransportFailure::Operation operation);

template <class NextLayer>
class BasicStreamSession : public StoppableSession,
                           public std::enable_shared_from_this<BasicStreamSession<NextLayer>> {
  public:
    /// Takes over the connection of an HTTP session whose request is the
    /// upgrade to the stream that `machine` serves, with its place under
    /// the connection limits.
    BasicStreamSession(NextLayer&& next, std::unique_ptr<StreamMachine> machine,
                       ClientShares::Lease lease = {})
        : lease_(std::move(lease)),
          machine_(std::move(machine)),
          ws_(std::move(next)),
          timer_(ws_.get_executor()) {}

    /// Answers the upgrade request and starts the exchange.
    void start(Request request);
    /// Graceful stop: what is queued is written, then an `error`
    /// "shutting_down" and the close. Safe from any thread.
    void stop() override;

  private:
    using Clock = StreamMachine::Clock;
    using Operation = TransportFailure::Operation;

    void onAccept(boost::beast::error_code ec);
    void read();
    void onRead(boost::beast::error_code ec, size_t bytes);
    void onWrite(boost::beast::error_code ec, size_t bytes);
    void fail(boost::beast::error_code ec, Operation operation);
    void scheduleTick();
    void perform(const StreamActions& actions);
    void perform(const WriteMessage& action);
    void perform(const CloseHandshake& action);
    void perform(const Disconnect& action);

    ClientShares::Lease lease_;
    std::unique_ptr<StreamMachine> machine_;
    boost::beast::websocket::stream<NextLayer> ws_;
    boost::beast::flat_buffer buffer_;
    boost::asio::steady_timer timer_;
    std::chrono::milliseconds tickInterval_{};
    /// The message being written: its buffers live until the write ends.
    std::shared_ptr<const OutgoingMessage> writing_;
};

using StreamSession = BasicStreamSession<ConnectionStream>;

template <class NextLayer>
void BasicStreamSession<NextLayer>::start(Request request) {
    namespace websocket = boost::beast::websocket;
    const StreamMachine::Transport t = machine_->transport();
    tickInterval_ = t.tickInterval;
    // The WebSocket layer owns the timeouts from here on.
    auto& lowest = boost::beast::get_lowest_layer(ws_);
    if constexpr (requires { lowest.expires_never(); }) lowest.expires_never();
    ws_.set_option(websocket::stream_base::timeout{t.handshakeTimeout, t.idleTimeout, true});
    ws_.set_option(
        websocket::stream_base::decorator([name = t.serverName](websocket::response_type& res) {
            res.set(beast_http::field::server, name);
        }));
    ws_.read_message_max(t.readLimit);
    ws_.async_accept(request, boost::beast::bind_front_handler(&BasicStreamSession::onAccept,
                                                               this->shared_from_this()));
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::stop() {
    boost::asio::dispatch(ws_.get_executor(), [self = this->shared_from_this()] {
        self->perform(self->machine_->onStop(Clock::now()));
    });
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::onAccept(boost::beast::error_code ec) {
    if (ec) return fail(ec, Operation::Upgrade);
    perform(machine_->onAccepted(Clock::now()));
    if (machine_->closed()) return;
    scheduleTick();
    read();
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::read() {
    ws_.async_read(buffer_, boost::beast::bind_front_handler(&BasicStreamSession::onRead,
                                                             this->shared_from_this()));
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::onRead(boost::beast::error_code ec, size_t) {
    if (ec) return fail(ec, Operation::Read);
    const std::string message = boost::beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    perform(machine_->onMessage(ws_.got_text(), message, Clock::now()));
    if (!machine_->closed()) read();
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::onWrite(boost::beast::error_code ec, size_t bytes) {
    writing_.reset();
    if (ec) return fail(ec, Operation::Write);
    perform(machine_->onWritten(bytes, Clock::now()));
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::fail(boost::beast::error_code ec, Operation operation) {
    perform(machine_->onFailed(failureOf(ec, operation), Clock::now()));
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::scheduleTick() {
    timer_.expires_after(tickInterval_);
    timer_.async_wait([self = this->shared_from_this()](boost::beast::error_code ec) {
        if (ec) return;
        self->perform(self->machine_->onTick(Clock::now()));
        if (!self->machine_->closed()) self->scheduleTick();
    });
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::perform(const StreamActions& actions) {
    for (const StreamAction& a : actions) std::visit([this](const auto& x) { perform(x); }, a);
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::perform(const WriteMessage& action) {
    namespace net = boost::asio;
    writing_ = action.message;
    const OutgoingMessage& m = *writing_;
    auto done =
        boost::beast::bind_front_handler(&BasicStreamSession::onWrite, this->shared_from_this());
    ws_.text(!m.frame);
    if (!m.frame) return ws_.async_write(net::buffer(m.text), std::move(done));
    const std::array<net::const_buffer, 2> frame = {net::buffer(m.head), net::buffer(m.payload)};
    ws_.async_write(frame, std::move(done));
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::perform(const CloseHandshake&) {
    ws_.async_close(boost::beast::websocket::close_code::normal,
                    [self = this->shared_from_this()](boost::beast::error_code) {
                        self->perform(self->machine_->onCloseDone(Clock::now()));
                    });
}

template <class NextLayer>
void BasicStreamSession<NextLayer>::perform(const Disconnect&) {
    timer_.cancel();
    auto& lowest = boost::beast::get_lowest_layer(ws_);
    if constexpr (requires { lowest.socket(); }) {
        boost::beast::error_code ec;
        lowest.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
        lowest.socket().close(ec);
    } else {
        lowest.close();
    }
}

}  // namespace mcvr::server
