#pragma once
// One WebSocket connection to a server's stream, used blocking: connect
// (over TLS for an https:// or wss:// URL, with the server's certificate
// verified and its name checked; never plain instead) and upgrade, write a
// text message, read the next message. Underneath,
// each call runs Beast's asynchronous operation to completion, so that the
// WebSocket layer's timeouts apply (a server that stops answering, even its
// pings, is noticed) without a thread per connection.

#include <chrono>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/ssl/ssl_stream.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <boost/beast/websocket/stream.hpp>

#include "client/stream_url.h"
#include "core/util/error.h"

namespace mcvr::client {

/// The connection ended before the stream did (reset, closed, silent past
/// the timeout): a client may reconnect and resume.
class ConnectionLost : public Error {
  public:
    using Error::Error;
};

/// The server cannot be reached, its certificate cannot be verified, or it
/// answers the upgrade with something that is not an mcvr stream.
class ConnectFailed : public Error {
  public:
    using Error::Error;
};

class StreamConnection {
  public:
    struct Message {
        bool binary = false;
        std::vector<uint8_t> bytes;
        std::string text() const { return {bytes.begin(), bytes.end()}; }
    };

    /// Connects to `url`'s host and upgrades to its stream, with
    /// `Authorization: Bearer TOKEN` when `token` is not empty; messages
    /// larger than `maxMessageBytes` end the connection. A secure URL's
    /// server certificate must chain to a CA of `caFile` (PEM), or of the
    /// system's store when it is empty. Throws ConnectFailed naming the
    /// address, what failed and the likely remedy.
    StreamConnection(const StreamUrl& url, uint64_t maxMessageBytes,
                     std::chrono::milliseconds timeout = std::chrono::seconds(30),
                     const std::string& token = "", const std::string& caFile = "");
    ~StreamConnection();

    /// Throw ConnectionLost when the connection is gone.
    void send(const std::string& text);
    Message read();
    /// Closes with the WebSocket close handshake; errors are ignored.
    void close();

  private:
    using PlainSocket = boost::beast::websocket::stream<boost::beast::tcp_stream>;
    using TlsSocket =
        boost::beast::websocket::stream<boost::beast::ssl_stream<boost::beast::tcp_stream>>;

    template <typename Start>
    boost::beast::error_code run(Start&& start);
    /// Calls `f` with the WebSocket, whichever its transport.
    template <typename F>
    decltype(auto) withSocket(F&& f) {
        return std::visit(std::forward<F>(f), ws_);
    }
    void connect(const StreamUrl& url, std::chrono::milliseconds timeout);
    void secureHandshake(const StreamUrl& url, std::chrono::milliseconds timeout);
    void upgrade(const StreamUrl& url, uint64_t maxMessageBytes, std::chrono::milliseconds timeout,
                 const std::string& token);
    [[noreturn]] void lost(boost::beast::error_code ec, const char* what) const;

    std::string where_;
    boost::asio::io_context io_;
    boost::asio::ssl::context tls_;
    std::variant<PlainSocket, TlsSocket> ws_;
    boost::beast::flat_buffer buffer_;
    bool open_ = false;
};

}  // namespace mcvr::client
