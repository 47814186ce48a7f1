#include "client/stream_connection.h"

#include "client/tls_verification.h"

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/websocket/error.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

namespace mcvr::client {
namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {

/// What to do about a 401 (no token, on a server with tokens) or a 404 to a
/// token: the server answers a guarded volume as it answers a missing one.
std::string credentialHint(unsigned status, bool sentToken) {
    if (status == 401)
        return " (no such open volume: if it is guarded, give its token with --token-file FILE "
               "or the MCVR_TOKEN environment variable)";
    if (status == 404 && sentToken)
        return " (no such volume, or the server does not accept this token for it: check the "
               "volume's name and the token file or MCVR_TOKEN)";
    return "";
}

}  // namespace

template <typename Start>
beast::error_code StreamConnection::run(Start&& start) {
    beast::error_code result;
    bool done = false;
    start([&](beast::error_code ec, auto&&...) {
        result = ec;
        done = true;
    });
    io_.restart();
    while (!done && io_.run_one() > 0) {
    }
    return result;
}

StreamConnection::StreamConnection(const StreamUrl& url, uint64_t maxMessageBytes,
                                   std::chrono::milliseconds timeout, const std::string& token,
                                   const std::string& caFile)
    : where_(url.authority()),
      tls_(clientTlsContext(url.secure ? caFile : "")),
      ws_(url.secure
              ? std::variant<PlainSocket, TlsSocket>(std::in_place_type<TlsSocket>, io_, tls_)
              : std::variant<PlainSocket, TlsSocket>(std::in_place_type<PlainSocket>, io_)) {
    connect(url, timeout);
    if (url.secure) secureHandshake(url, timeout);
    upgrade(url, maxMessageBytes, timeout, token);
    open_ = true;
}

void StreamConnection::connect(const StreamUrl& url, std::chrono::milliseconds timeout) {
    tcp::resolver resolver(io_);
    beast::error_code ec;
    const auto endpoints = resolver.resolve(url.host, std::to_string(url.port), ec);
    if (ec) throw ConnectFailed("cannot resolve " + url.host + ": " + ec.message());
    auto& tcpStream = withSocket([](auto& ws) -> auto& { return beast::get_lowest_layer(ws); });
    tcpStream.expires_after(timeout);
    ec = run([&](auto h) { tcpStream.async_connect(endpoints, h); });
    if (ec)
        throw ConnectFailed("cannot connect to " + where_ + ": " + ec.message() +
                            " (is `mcvr-server serve` running there?)");
    tcpStream.expires_never();
}

// The handshake fails unless the certificate chains to a trusted CA and
// names the host: an https:// URL is never served over plain instead.
void StreamConnection::secureHandshake(const StreamUrl& url, std::chrono::milliseconds timeout) {
    auto& tls = std::get<TlsSocket>(ws_).next_layer();
    expectServerName(tls.native_handle(), url.host);
    beast::get_lowest_layer(tls).expires_after(timeout);
    const beast::error_code ec =
        run([&](auto h) { tls.async_handshake(net::ssl::stream_base::client, h); });
    beast::get_lowest_layer(tls).expires_never();
    if (!ec) return;
    const std::string refused = certificateFailure(tls.native_handle());
    if (!refused.empty())
        throw ConnectFailed("the TLS certificate of " + where_ + " is not trusted: " + refused +
                            " (for a server with its own CA, give that CA with --ca-file FILE; "
                            "the certificate must name " +
                            url.host + ")");
    throw ConnectFailed("the TLS handshake with " + where_ + " failed: " + ec.message() +
                        " (does the server speak TLS? `serve --tls-cert` does; use http:// "
                        "for one that does not)");
}

void StreamConnection::upgrade(const StreamUrl& url, uint64_t maxMessageBytes,
                               std::chrono::milliseconds timeout, const std::string& token) {
    websocket::response_type res;
    const beast::error_code ec = withSocket([&](auto& ws) {
        ws.set_option(websocket::stream_base::timeout{timeout, timeout, true});
        ws.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
            req.set(beast::http::field::user_agent, "mcvr-client");
            if (!token.empty()) req.set(beast::http::field::authorization, "Bearer " + token);
        }));
        ws.read_message_max(maxMessageBytes);
        return run(
            [&](auto h) { ws.async_handshake(res, url.authority(), url.streamTarget(), h); });
    });
    if (ec == websocket::error::upgrade_declined)
        throw ConnectFailed(url.origin() + url.streamTarget() + " answered " +
                            std::to_string(res.result_int()) + " instead of a WebSocket stream" +
                            (res.body().empty() ? "" : ": " + res.body().substr(0, 512)) +
                            credentialHint(res.result_int(), !token.empty()));
    if (ec)
        throw ConnectFailed("the WebSocket upgrade at " + where_ + " failed: " + ec.message() +
                            " (is it an mcvr server?)");
}

StreamConnection::~StreamConnection() {
    if (!open_) return;
    beast::error_code ec;
    withSocket([&](auto& ws) { beast::get_lowest_layer(ws).socket().close(ec); });
}

void StreamConnection::lost(beast::error_code ec, const char* what) const {
    throw ConnectionLost("the connection to " + where_ + " was lost while " + what + ": " +
                         ec.message());
}

void StreamConnection::send(const std::string& text) {
    const beast::error_code ec = withSocket([&](auto& ws) {
        ws.text(true);
        return run([&](auto h) { ws.async_write(net::buffer(text), h); });
    });
    if (ec) lost(ec, "sending");
}

StreamConnection::Message StreamConnection::read() {
    buffer_.clear();
    const beast::error_code ec =
        withSocket([&](auto& ws) { return run([&](auto h) { ws.async_read(buffer_, h); }); });
    if (ec == websocket::error::closed) {
        const auto reason = withSocket([](auto& ws) { return ws.reason(); });
        throw ConnectionLost(
            "the server at " + where_ + " closed the stream (code " + std::to_string(reason.code) +
            (reason.reason.empty()
                 ? ""
                 : ", " + std::string(reason.reason.data(), reason.reason.size())) +
            ")");
    }
    if (ec) lost(ec, "reading");
    Message m;
    m.binary = withSocket([](auto& ws) { return ws.got_binary(); });
    const auto data = buffer_.cdata();
    const auto* p = static_cast<const uint8_t*>(data.data());
    m.bytes.assign(p, p + data.size());
    return m;
}

void StreamConnection::close() {
    if (!open_) return;
    withSocket(
        [&](auto& ws) { run([&](auto h) { ws.async_close(websocket::close_code::normal, h); }); });
    open_ = false;
}

}  // namespace mcvr::client
