#pragma once
// What a reverse proxy says of the request it passes on: the scheme and the
// host the client used, from RFC 7239's Forwarded (proto=, host=) or else
// from X-Forwarded-Proto and X-Forwarded-Host, and the client's address,
// from Forwarded's for= or else X-Forwarded-For. Each proxy on the way appends
// its own element, so only the last one, which the proxy next to the server
// wrote, is read: an earlier one may be the client's own invention. Nothing
// is checked here beyond the syntax of the headers; HostPolicy decides
// whether to believe them and checks the host as it checks a Host.

#include <optional>
#include <string>

#include <boost/asio/ip/address.hpp>

#include "server/net/http_message.h"

namespace mcvr::server {

struct ForwardedOrigin {
    std::string proto;  ///< as the proxy wrote it, empty when it says none
    std::string host;   ///< as the proxy wrote it, empty when it says none
    const char* protoHeader = "X-Forwarded-Proto";  ///< where each came from, for messages
    const char* hostHeader = "X-Forwarded-Host";
};

/// The last proxy's proto and host: Forwarded's where it gives them, else
/// the X-Forwarded- headers' last values.
ForwardedOrigin forwardedOrigin(const Request& request);

/// The client's address as the last proxy reports it: Forwarded's for= where
/// its last element gives one, else X-Forwarded-For's last entry; an IPv4
/// or IPv6 literal, bracketed or not, with or without a port. Nothing when
/// neither header names one, or the value is no address ("unknown", an
/// obfuscated name, garbage).
std::optional<boost::asio::ip::address> forwardedFor(const Request& request);

}  // namespace mcvr::server
