// Fuzz target: what a reverse proxy says of a request (server/net/policy/
// forwarded.h): Forwarded, X-Forwarded-For, -Proto and -Host, read for the
// client's address (the per-client shares) and for the server's own base
// URL (HostPolicy with --trust-proxy). Each input line is one header field:
// its first byte names the field (F Forwarded, f X-Forwarded-For, p
// X-Forwarded-Proto, h X-Forwarded-Host, anything else Host), the rest is
// its value, without the CR and NUL bytes the HTTP parser refuses.

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "server/net/json_error.h"
#include "server/net/policy/client_shares.h"
#include "server/net/policy/forwarded.h"
#include "server/net/policy/host_policy.h"

namespace {

const char* fieldOf(char c) {
    switch (c) {
        case 'F':
            return "Forwarded";
        case 'f':
            return "X-Forwarded-For";
        case 'p':
            return "X-Forwarded-Proto";
        case 'h':
            return "X-Forwarded-Host";
        default:
            return "Host";
    }
}

mcvr::server::Request requestOf(std::string_view text) {
    mcvr::server::Request r;
    while (!text.empty()) {
        const size_t end = std::min(text.find('\n'), text.size());
        std::string value(text.substr(1, end > 0 ? end - 1 : 0));
        std::erase_if(value, [](char c) { return c == '\r' || c == '\0'; });
        if (end > 0) r.insert(fieldOf(text[0]), value);
        text.remove_prefix(std::min(end + 1, text.size()));
    }
    return r;
}

// HostPolicy's promise: no byte of a base URL needs escaping.
bool safeUrlByte(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' ||
           c == ':' || c == '/' || c == '[' || c == ']';
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const mcvr::server::Request r =
        requestOf(std::string_view(reinterpret_cast<const char*>(data), size));
    if (const auto client = mcvr::server::forwardedFor(r))
        if (mcvr::server::ClientShares::clientOf(*client).empty()) std::abort();
    mcvr::server::forwardedOrigin(r);
    static const mcvr::server::HostPolicy policy(
        {"127.0.0.1", "", {"mcvr"}, {}, /*trustProxy=*/true});
    try {
        policy.checkHost(r[boost::beast::http::field::host]);  // as the session does first
        const std::string base = policy.baseUrl(r, false);
        if (!std::all_of(base.begin(), base.end(), safeUrlByte)) std::abort();
    } catch (const mcvr::server::HttpError&) {
    }
    return 0;
}
