#pragma once
// The byte stream of one server connection: plain TCP, or TLS over TCP when
// the server has a certificate. Every room's session reads and writes it
// alike (it is an AsyncStream, and a Beast WebSocket runs over it), so one
// session serves HTTP and HTTPS, WS and WSS; the choice is made once per
// connection, at accept. Its lowest layer is the tcp_stream either way,
// which holds the timeouts and is what closing closes.

#include <utility>
#include <variant>

#include <boost/asio/async_result.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/core/role.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/ssl/ssl_stream.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <boost/beast/websocket/teardown.hpp>

namespace mcvr::server {

class ConnectionStream {
  public:
    using TcpStream = boost::beast::tcp_stream;
    using TlsStream = boost::beast::ssl_stream<TcpStream>;
    using executor_type = TcpStream::executor_type;

    /// A plain connection.
    explicit ConnectionStream(TcpStream&& tcp) : stream_(std::move(tcp)) {}
    /// A TLS connection whose server handshake is still to be made.
    ConnectionStream(TcpStream&& tcp, boost::asio::ssl::context& tls)
        : stream_(std::in_place_type<TlsStream>, std::move(tcp), tls) {}

    /// Whether the connection is TLS (the request came over HTTPS or WSS).
    bool secure() const { return std::holds_alternative<TlsStream>(stream_); }
    /// The TLS layer; only for a secure() stream.
    TlsStream& tls() { return std::get<TlsStream>(stream_); }

    /// The TCP stream under TLS, if any: what beast::get_lowest_layer
    /// reaches, for timeouts and closing.
    TcpStream& next_layer() {
        return std::visit([](auto& s) -> TcpStream& { return boost::beast::get_lowest_layer(s); },
                          stream_);
    }
    executor_type get_executor() noexcept { return next_layer().get_executor(); }
    boost::asio::ip::tcp::socket& socket() { return next_layer().socket(); }
    void expires_after(std::chrono::steady_clock::duration d) { next_layer().expires_after(d); }
    void expires_never() { next_layer().expires_never(); }
    /// Closes the socket at once (no TLS close_notify: every response is
    /// delimited by its own length or boundary, so none can be cut short
    /// unnoticed).
    void close() { next_layer().close(); }

    template <class MutableBuffers, class Token>
    auto async_read_some(const MutableBuffers& buffers, Token&& token) {
        return boost::asio::async_initiate<Token, void(boost::beast::error_code, std::size_t)>(
            [this](auto handler, const MutableBuffers& b) {
                std::visit([&](auto& s) { s.async_read_some(b, std::move(handler)); }, stream_);
            },
            token, buffers);
    }

    template <class ConstBuffers, class Token>
    auto async_write_some(const ConstBuffers& buffers, Token&& token) {
        return boost::asio::async_initiate<Token, void(boost::beast::error_code, std::size_t)>(
            [this](auto handler, const ConstBuffers& b) {
                std::visit([&](auto& s) { s.async_write_some(b, std::move(handler)); }, stream_);
            },
            token, buffers);
    }

    /// The WebSocket close handshake's end of the transport: TLS's own
    /// shutdown when secure, the socket's otherwise (found by Beast
    /// through argument-dependent lookup).
    friend void teardown(boost::beast::role_type role, ConnectionStream& s,
                         boost::beast::error_code& ec) {
        using boost::beast::websocket::teardown;
        std::visit([&](auto& layer) { teardown(role, layer, ec); }, s.stream_);
    }
    template <class Handler>
    friend void async_teardown(boost::beast::role_type role, ConnectionStream& s,
                               Handler&& handler) {
        using boost::beast::websocket::async_teardown;
        std::visit(
            [&](auto& layer) { async_teardown(role, layer, std::forward<Handler>(handler)); },
            s.stream_);
    }

  private:
    std::variant<TcpStream, TlsStream> stream_;
};

}  // namespace mcvr::server
