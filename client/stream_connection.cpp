#include "client/stream_connection.h"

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

/// What to do about a 401 or 403: the volume is guarded.
std::string credentialHint(unsigned status, bool sentToken) {
    if (status != 401 && status != 403) return "";
    return sentToken ? " (the server does not accept this token for the volume: check the token "
                       "file or MCVR_TOKEN)"
                     : " (the volume is guarded: give its token with --token-file FILE or the "
                       "MCVR_TOKEN environment variable)";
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
                                   std::chrono::milliseconds timeout, const std::string& token)
    : where_(url.authority()), ws_(io_) {
    tcp::resolver resolver(io_);
    beast::error_code ec;
    const auto endpoints = resolver.resolve(url.host, std::to_string(url.port), ec);
    if (ec) throw ConnectFailed("cannot resolve " + url.host + ": " + ec.message());
    auto& tcpStream = beast::get_lowest_layer(ws_);
    tcpStream.expires_after(timeout);
    ec = run([&](auto h) { tcpStream.async_connect(endpoints, h); });
    if (ec)
        throw ConnectFailed("cannot connect to " + where_ + ": " + ec.message() +
                            " (is `mcvr-server serve` running there?)");
    tcpStream.expires_never();
    ws_.set_option(websocket::stream_base::timeout{timeout, timeout, true});
    ws_.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
        req.set(beast::http::field::user_agent, "mcvr-client");
        if (!token.empty()) req.set(beast::http::field::authorization, "Bearer " + token);
    }));
    ws_.read_message_max(maxMessageBytes);
    websocket::response_type res;
    ec = run([&](auto h) { ws_.async_handshake(res, url.authority(), url.streamTarget(), h); });
    if (ec == websocket::error::upgrade_declined)
        throw ConnectFailed("http://" + where_ + url.streamTarget() + " answered " +
                            std::to_string(res.result_int()) + " instead of a WebSocket stream" +
                            (res.body().empty() ? "" : ": " + res.body().substr(0, 512)) +
                            credentialHint(res.result_int(), !token.empty()));
    if (ec)
        throw ConnectFailed("the WebSocket upgrade at " + where_ + " failed: " + ec.message() +
                            " (is it an mcvr server?)");
    open_ = true;
}

StreamConnection::~StreamConnection() {
    if (!open_) return;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
}

void StreamConnection::lost(beast::error_code ec, const char* what) const {
    throw ConnectionLost("the connection to " + where_ + " was lost while " + what + ": " +
                         ec.message());
}

void StreamConnection::send(const std::string& text) {
    ws_.text(true);
    const beast::error_code ec = run([&](auto h) { ws_.async_write(net::buffer(text), h); });
    if (ec) lost(ec, "sending");
}

StreamConnection::Message StreamConnection::read() {
    buffer_.clear();
    const beast::error_code ec = run([&](auto h) { ws_.async_read(buffer_, h); });
    if (ec == websocket::error::closed) {
        const auto reason = ws_.reason();
        throw ConnectionLost(
            "the server at " + where_ + " closed the stream (code " + std::to_string(reason.code) +
            (reason.reason.empty()
                 ? ""
                 : ", " + std::string(reason.reason.data(), reason.reason.size())) +
            ")");
    }
    if (ec) lost(ec, "reading");
    Message m;
    m.binary = ws_.got_binary();
    const auto data = buffer_.cdata();
    const auto* p = static_cast<const uint8_t*>(data.data());
    m.bytes.assign(p, p + data.size());
    return m;
}

void StreamConnection::close() {
    if (!open_) return;
    run([&](auto h) { ws_.async_close(websocket::close_code::normal, h); });
    open_ = false;
}

}  // namespace mcvr::client
