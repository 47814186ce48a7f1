#pragma once
// Accepts connections and hands each to an HttpSession on its own strand
// (registered for a graceful shutdown) with the place ClientShares gives it:
// within the client's share and the server's limit, or in the reserve for
// the exempt routes. One that finds no place gets a 503 and is closed (and
// is logged at most once a second, with the count since, so that a flood of
// them cannot flood the log). Accept errors (out of descriptors) back off
// briefly instead of spinning. With a TLS context every connection is TLS:
// its place under the limits is taken before its handshake.

#include <chrono>
#include <memory>
#include <string>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>

#include "server/net/http_session.h"

namespace mcvr::server {

class Listener : public std::enable_shared_from_this<Listener> {
  public:
    /// Binds and listens on `endpoint`; throws Error naming the address
    /// and the reason when it cannot. Connections are TLS with `tls`
    /// (which must outlive the listener and its sessions), else plain.
    Listener(boost::asio::io_context& io, const boost::asio::ip::tcp::endpoint& endpoint,
             HttpContext& context, const Router& router, boost::asio::ssl::context* tls = nullptr);

    /// The port bound (the one picked when the endpoint asked for port 0).
    uint16_t port() const { return port_; }
    void start();
    /// Stops accepting; safe from any thread.
    void stop();

  private:
    void accept();
    void onAccept(boost::beast::error_code ec, boost::asio::ip::tcp::socket socket);
    void refuse(boost::asio::ip::tcp::socket& socket, const std::string& client);

    boost::asio::io_context& io_;
    boost::asio::ip::tcp::acceptor acceptor_;
    boost::asio::steady_timer backoff_;
    HttpContext& context_;
    const Router& router_;
    boost::asio::ssl::context* tls_;
    uint16_t port_ = 0;
    std::chrono::steady_clock::time_point lastRefusalLog_{};
    uint64_t refusedSinceLog_ = 0;
};

}  // namespace mcvr::server
