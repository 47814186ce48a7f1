#include "client/stream_url.h"

#include "core/util/error.h"
#include "core/util/parse.h"
#include "protocol/client_messages.h"

namespace mcvr::client {
namespace {

constexpr std::string_view kVolumes = "/api/v1/volumes/";

[[noreturn]] void bad(std::string_view url, const std::string& why) {
    throw ArgumentError("'" + std::string(url) + "' is not a volume URL: " + why +
                        "; expected http[s]://HOST:PORT/api/v1/volumes/NAME");
}

/// The length of the URL's scheme and "://", and whether it is TLS; 0 for
/// a scheme the client does not speak.
size_t schemeOf(std::string_view url, bool* secure) {
    struct Scheme {
        std::string_view prefix;
        bool secure;
    };
    for (const Scheme s : {Scheme{"http://", false}, Scheme{"ws://", false},
                           Scheme{"https://", true}, Scheme{"wss://", true}}) {
        if (url.substr(0, s.prefix.size()) != s.prefix) continue;
        *secure = s.secure;
        return s.prefix.size();
    }
    return 0;
}

}  // namespace

StreamUrl StreamUrl::parse(std::string_view url) {
    StreamUrl u;
    const size_t scheme = schemeOf(url, &u.secure);
    if (scheme == 0) bad(url, "it does not start with http://, https://, ws:// or wss://");
    if (u.secure) u.port = 443;
    const std::string_view rest = url.substr(scheme);
    const size_t slash = rest.find('/');
    if (slash == std::string_view::npos) bad(url, "it has no path");
    std::string_view hostPort = rest.substr(0, slash);
    const std::string_view path = rest.substr(slash);
    // A port follows the last colon, unless that colon is inside an IPv6
    // address, which a URL puts in brackets ([::1]:8080).
    const size_t colon = hostPort.rfind(':');
    const size_t bracket = hostPort.rfind(']');
    const bool hasPort =
        colon != std::string_view::npos &&
        (bracket == std::string_view::npos ? hostPort.find(':') == colon : colon > bracket);
    if (hasPort) {
        u.port = uint16_t(parseInteger(hostPort.substr(colon + 1), "the URL's port", 1, 65535));
        hostPort = hostPort.substr(0, colon);
    }
    if (hostPort.size() > 2 && hostPort.front() == '[' && hostPort.back() == ']')
        hostPort = hostPort.substr(1, hostPort.size() - 2);  // [::1]
    if (hostPort.empty()) bad(url, "it names no host");
    u.host = std::string(hostPort);
    if (path.substr(0, kVolumes.size()) != kVolumes)
        bad(url, "its path does not start with /api/v1/volumes/");
    std::string_view name = path.substr(kVolumes.size());
    if (!name.empty() && name.back() == '/') name.remove_suffix(1);
    if (!protocol::isValidVolumeName(name) || name.find('?') != std::string_view::npos)
        bad(url, "'" + std::string(name) + "' is not a volume name");
    u.volume = std::string(name);
    return u;
}

std::string StreamUrl::streamTarget() const {
    return std::string(kVolumes) + volume + "/stream";
}

std::string StreamUrl::authority() const {
    const bool v6 = host.find(':') != std::string::npos;
    return (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

std::string StreamUrl::origin() const {
    return (secure ? "https://" : "http://") + authority();
}

}  // namespace mcvr::client
