#include "server/net/http_message.h"

#include <type_traits>

namespace mcvr::server {

std::string_view trimWhitespace(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

beast_http::status responseStatus(const Response& response) {
    return std::visit([](const auto& r) { return r.result(); }, response);
}

Response headOnly(Response&& response) {
    return std::visit(
        [](auto&& r) -> Response {
            using T = std::decay_t<decltype(r)>;
            if constexpr (std::is_same_v<T, EmptyResponse>) {
                return std::move(r);
            } else {
                // Content-Length must describe the body a GET would have had.
                r.content_length(r.payload_size().value_or(0));
                return EmptyResponse{std::move(r.base())};
            }
        },
        std::move(response));
}

}  // namespace mcvr::server
