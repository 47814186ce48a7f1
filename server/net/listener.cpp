#include "server/net/listener.h"

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core/bind_handler.hpp>

#include "core/util/error.h"

namespace mcvr::server {
namespace net = boost::asio;
using tcp = net::ip::tcp;

Listener::Listener(net::io_context& io, const tcp::endpoint& endpoint, HttpContext& context,
                   const Router& router)
    : io_(io),
      acceptor_(net::make_strand(io)),
      backoff_(acceptor_.get_executor()),
      context_(context),
      router_(router) {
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
    if (context_.metrics.connectionsOpen.load() >= context_.limits.maxConnections) {
        context_.log.event(
            "connection",
            {{"closed", "limit"},
             {"why", "the connection limit of " + std::to_string(context_.limits.maxConnections) +
                         " is reached"}});
        HttpSession::refuse(socket, context_.metrics);
    } else {
        auto session = std::make_shared<HttpSession>(std::move(socket), context_, router_);
        context_.sessions.add(session);
        session->start();
    }
    accept();
}

}  // namespace mcvr::server
