#pragma once
// The Sec-WebSocket-Key of an upgrade request. RFC 6455 asks for a
// base64-encoded 16-byte nonce; Beast's handshake accepts any value, an
// empty one included, so the router checks it before it hands a connection
// over to a WebSocket.

#include <string_view>

#include "server/net/http_message.h"

namespace mcvr::server {

/// Whether `key` is 16 bytes in base64: 22 base64 characters and "==".
bool isWebSocketKey(std::string_view key);

/// Throws HttpError 400 bad_request unless the request has exactly one
/// Sec-WebSocket-Key and it is a valid key.
void checkWebSocketKey(const Request& request);

}  // namespace mcvr::server
