#include "server/net/policy/host_policy.h"

#include <algorithm>
#include <cctype>
#include <optional>

#include <boost/asio/ip/address.hpp>

#include "core/util/error.h"
#include "server/net/json_error.h"
#include "server/net/policy/forwarded.h"

namespace mcvr::server {
namespace {

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

bool nameChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_';
}

bool isAddress(std::string_view s) {
    boost::system::error_code ec;
    boost::asio::ip::make_address(std::string(s), ec);
    return !ec;
}

/// The host of "host[:port]" ("[v6]" without its brackets), lower-cased,
/// or nothing when it is not one: a name of name characters, an IPv4
/// literal, a bracketed IPv6 literal, and at most a port of 1 to 5 digits.
std::optional<std::string> hostOf(std::string_view authority) {
    std::string_view host = authority, port;
    if (authority.substr(0, 1) == "[") {
        const size_t close = authority.find(']');
        if (close == std::string_view::npos) return std::nullopt;
        host = authority.substr(1, close - 1);
        const std::string_view rest = authority.substr(close + 1);
        if (!rest.empty() && rest[0] != ':') return std::nullopt;
        port = rest.empty() ? rest : rest.substr(1);
        boost::system::error_code ec;
        if (!boost::asio::ip::make_address(std::string(host), ec).is_v6() || ec)
            return std::nullopt;
    } else if (const size_t colon = authority.find(':'); colon != std::string_view::npos) {
        host = authority.substr(0, colon);
        port = authority.substr(colon + 1);
        if (port.empty()) return std::nullopt;
    }
    if (host.empty() || port.size() > 5) return std::nullopt;
    if (!std::all_of(port.begin(), port.end(),
                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
        return std::nullopt;
    if (authority[0] != '[' && !std::all_of(host.begin(), host.end(), nameChar))
        return std::nullopt;
    return lower(host);
}

/// "scheme://authority" and what follows, of an http or https URL.
struct Url {
    std::string origin;  ///< "scheme://authority", lower-cased
    std::string host;
    std::string path;  ///< "" or "/..." without a trailing slash
};

std::optional<Url> parseUrl(std::string_view text) {
    const size_t sep = text.find("://");
    if (sep == std::string_view::npos) return std::nullopt;
    const std::string scheme = lower(text.substr(0, sep));
    if (scheme != "http" && scheme != "https") return std::nullopt;
    const std::string_view rest = text.substr(sep + 3);
    const size_t slash = std::min(rest.find('/'), rest.size());
    const auto host = hostOf(rest.substr(0, slash));
    if (!host) return std::nullopt;
    std::string path(rest.substr(slash));
    while (!path.empty() && path.back() == '/') path.pop_back();
    if (!std::all_of(path.begin(), path.end(), [](char c) { return nameChar(c) || c == '/'; }))
        return std::nullopt;
    return Url{scheme + "://" + lower(rest.substr(0, slash)), *host, path};
}

bool listensLocally(const std::string& bind) {
    if (bind == "localhost") return true;
    boost::system::error_code ec;
    const auto address = boost::asio::ip::make_address(bind, ec);
    return !ec && (address.is_loopback() || address.is_unspecified());
}

}  // namespace

HostPolicy::HostPolicy(Options options)
    : options_(std::move(options)), localhostAllowed_(listensLocally(options_.bind)) {
    if (!options_.publicUrl.empty()) {
        const auto url = parseUrl(options_.publicUrl);
        if (!url)
            throw ArgumentError("--public-url " + options_.publicUrl +
                                ": expected http[s]://host[:port][/path], the URL clients use");
        publicHost_ = url->host;
        publicOrigin_ = url->origin;
        options_.publicUrl = url->origin + url->path;
    }
    for (std::string& origin : options_.allowOrigins) {
        const auto page = webOrigin(origin);
        if (!page)
            throw ArgumentError("--allow-origin " + origin +
                                ": expected http[s]://host[:port], a web page's origin");
        origin = *page;
    }
    for (std::string& host : options_.allowHosts) {
        const auto name = hostOf(host);
        if (!name || host.find(':') != std::string::npos)
            throw ArgumentError("--allow-host " + host + ": expected a host name without a port");
        host = *name;
    }
}

HostPolicy::HostPolicy() : HostPolicy(Options{}) {}

bool HostPolicy::nameAllowed(std::string_view name) const {
    if (isAddress(name)) return true;
    if (name == "localhost") return localhostAllowed_;
    if (name == publicHost_) return true;
    return std::find(options_.allowHosts.begin(), options_.allowHosts.end(), name) !=
           options_.allowHosts.end();
}

void HostPolicy::checkName(std::string_view authority, const std::string& header) const {
    const auto name = hostOf(authority);
    if (!name) throw HttpError(ApiError::BadRequest, "the " + header + " is not host[:port]");
    if (!nameAllowed(*name))
        throw HttpError(ApiError::MisdirectedRequest,
                        "the " + header + " names '" + *name +
                            "', which is not a name of this server (a page of another site may "
                            "have been given this server's address): use its address, or start "
                            "it with --allow-host NAME or --public-url URL");
}

void HostPolicy::checkHost(std::string_view host) const {
    if (!host.empty()) checkName(host, "Host header");
}

void HostPolicy::checkOrigin(std::string_view origin, std::string_view host) const {
    if (origin.empty()) return;
    const auto page = webOrigin(origin);
    if (page) {
        const std::string own = page->substr(page->find("://") + 3);
        if (!host.empty() && own == lower(host)) return;
        if (*page == publicOrigin_) return;
        if (std::find(options_.allowOrigins.begin(), options_.allowOrigins.end(), *page) !=
            options_.allowOrigins.end())
            return;
    }
    throw HttpError(ApiError::ForbiddenOrigin,
                    "a WebSocket from a page of another site (Origin " +
                        (page ? *page : std::string("not a URL")) +
                        ") may not use this server: start it with --allow-origin ORIGIN to "
                        "allow that site");
}

std::string HostPolicy::baseUrl(const Request& request, bool secure) const {
    if (!options_.publicUrl.empty()) return options_.publicUrl;
    std::string scheme = secure ? "https" : "http";
    std::string host(request[beast_http::field::host]);
    if (host.empty()) host = "localhost";
    if (options_.trustProxy) {
        const ForwardedOrigin proxy = forwardedOrigin(request);
        if (!proxy.proto.empty()) {
            scheme = lower(proxy.proto);
            if (scheme != "http" && scheme != "https")
                throw HttpError(ApiError::BadRequest,
                                std::string("the proxy's ") + proxy.protoHeader +
                                    " says the scheme is neither http nor https: fix the proxy, "
                                    "or start the server without --trust-proxy");
        }
        if (!proxy.host.empty()) {
            checkName(proxy.host, std::string("proxy's ") + proxy.hostHeader);
            host = proxy.host;
        }
    }
    return scheme + "://" + host;
}

std::optional<std::string> webOrigin(std::string_view text) {
    const auto url = parseUrl(text);
    if (!url || !url->path.empty()) return std::nullopt;
    return url->origin;
}

}  // namespace mcvr::server
