#include "server/stream/stream_session.h"

#include <boost/asio/error.hpp>
#include <boost/asio/ssl/error.hpp>

namespace mcvr::server {

TransportFailure failureOf(const boost::beast::error_code& ec,
                           TransportFailure::Operation operation) {
    namespace net = boost::asio;
    using Kind = TransportFailure::Kind;
    if (ec == boost::beast::websocket::error::closed) return {operation, Kind::Closed, ""};
    if (ec == boost::beast::error::timeout) return {operation, Kind::Timeout, ""};
    if (ec == boost::beast::websocket::error::message_too_big) return {operation, Kind::TooBig, ""};
    if (ec == net::error::eof || ec == net::error::connection_reset ||
        ec == net::error::broken_pipe || ec == net::ssl::error::stream_truncated)
        return {operation, Kind::PeerGone, ""};
    return {operation, Kind::Other, ec.message()};
}

}  // namespace mcvr::server
