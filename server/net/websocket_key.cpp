#include "server/net/websocket_key.h"

#include <string>

#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

bool isBase64(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '+' ||
           c == '/';
}

}  // namespace

bool isWebSocketKey(std::string_view key) {
    if (key.size() != 24 || key.substr(22) != "==") return false;
    for (char c : key.substr(0, 22))
        if (!isBase64(c)) return false;
    return true;
}

void checkWebSocketKey(const Request& request) {
    const auto fields = request.equal_range(beast_http::field::sec_websocket_key);
    const auto count = std::distance(fields.first, fields.second);
    const std::string_view key =
        count == 1 ? std::string_view(fields.first->value()) : std::string_view();
    if (count != 1 || !isWebSocketKey(key))
        throw HttpError(ApiError::BadRequest,
                        count > 1 ? "the upgrade has " + std::to_string(count) +
                                        " Sec-WebSocket-Key fields; it needs exactly one"
                                  : "the upgrade's Sec-WebSocket-Key is '" +
                                        std::string(key.substr(0, 40)) +
                                        "'; it must be 16 random bytes in base64 (RFC 6455)");
}

}  // namespace mcvr::server
