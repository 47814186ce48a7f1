#pragma once
// The volume URL `mcvr-client view` is given,
// SCHEME://HOST[:PORT]/api/v1/volumes/NAME, and what the client connects to:
// the host, the port, whether over TLS, and the WebSocket target of the
// volume's stream. https:// and wss:// are TLS (port 443 by default),
// http:// and ws:// plain (port 80).

#include <cstdint>
#include <string>
#include <string_view>

namespace mcvr::client {

struct StreamUrl {
    std::string host;
    uint16_t port = 80;
    std::string volume;
    bool secure = false;  ///< TLS: https:// or wss://, never downgraded to plain

    /// Parses the URL; throws ArgumentError naming what is wrong and
    /// showing the expected form.
    static StreamUrl parse(std::string_view url);

    /// "/api/v1/volumes/NAME/stream".
    std::string streamTarget() const;
    /// "HOST:PORT", for messages and the Host header.
    std::string authority() const;
    /// "https://HOST:PORT" or "http://HOST:PORT", for messages.
    std::string origin() const;
};

}  // namespace mcvr::client
