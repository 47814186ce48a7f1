#include "server/net/listener.h"

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core/bind_handler.hpp>

#include "core/util/error.h"

namespace mcvr::server {
namespace net = boost::asio;
using tcp = net::ip::tcp;

Listener::Listener(net::io_context& io, const tcp::endpoint& endpoint, HttpContext& context,
                   const Router& router, net::ssl::context* tls)
    : io_(io),
      acceptor_(net::make_strand(io)),
      backoff_(acceptor_.get_executor()),
      context_(context),
      router_(router),
      tls_(tls) {
    boost::beast::error_code ec;
    const std::string where =
        endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
    auto check = [&](const char* what) {
        if (ec) throw Error("cannot " + std::string(what) + " " + where + ": " + ec.message());
    };
    acceptor_.open(endpoint.protocol(), ec);
    check("open a socket for");
    acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    check("set SO_REUSEADDR on");
    acceptor_.bind(endpoint, ec);
    check("bind to");
    acceptor_.listen(net::socket_base::max_listen_connections, ec);
    check("listen on");
    port_ = acceptor_.local_endpoint().port();
}

void Listener::start() {
    net::post(acceptor_.get_executor(),
              boost::beast::bind_front_handler(&Listener::accept, shared_from_this()));
}

void Listener::stop() {
    net::post(acceptor_.get_executor(), [self = shared_from_this()] {
        boost::beast::error_code ec;
        self->acceptor_.close(ec);
        self->backoff_.cancel();
    });
}

void Listener::accept() {
    if (!acceptor_.is_open()) return;
    acceptor_.async_accept(net::make_strand(io_), boost::beast::bind_front_handler(
                                                      &Listener::onAccept, shared_from_this()));
}

void Listener::onAccept(boost::beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (ec) {
        context_.log.event("accept_error", {{"error", ec.message()}});
        backoff_.expires_after(std::chrono::milliseconds(100));
        backoff_.async_wait(
            [self = shared_from_this()](boost::beast::error_code) { self->accept(); });
        return;
    }
    boost::beast::error_code gone;
    const auto peer = socket.remote_endpoint(gone);
    if (gone) {  // reset before it was accepted: nothing to answer
        socket.close(gone);
        return accept();
    }
    auto lease = context_.shares.admit(peer.address(), std::chrono::steady_clock::now());
    if (!lease) {
        refuse(socket, ClientShares::clientOf(peer.address()));
    } else {
        boost::beast::tcp_stream plain(std::move(socket));
        auto session = std::make_shared<HttpSession>(
            tls_ ? ConnectionStream(std::move(plain), *tls_) : ConnectionStream(std::move(plain)),
            context_, router_, std::move(*lease));
        context_.sessions.add(session);
        session->start();
    }
    accept();
}

void Listener::refuse(tcp::socket& socket, const std::string& client) {
    HttpSession::refuse(socket, context_.metrics, tls_ != nullptr);
    ++refusedSinceLog_;
    const auto now = std::chrono::steady_clock::now();
    if (now - lastRefusalLog_ < std::chrono::seconds(1)) return;
    const HttpLimits& l = context_.limits;
    context_.log.event(
        "connection",
        {{"closed", "limit"},
         {"remote", client},
         {"refused", refusedSinceLog_},
         {"why", "the connection limit of " + std::to_string(l.maxConnections) +
                     " or the client's share of " + std::to_string(l.clientConnections) +
                     " is reached, and so is the reserve for /healthz and /metrics"}});
    lastRefusalLog_ = now;
    refusedSinceLog_ = 0;
}

}  // namespace mcvr::server
