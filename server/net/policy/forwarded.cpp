#include "server/net/policy/forwarded.h"

#include <algorithm>
#include <cctype>
#include <string_view>
#include <vector>

namespace mcvr::server {
namespace {

/// The parts of `text` between the separators that stand outside quoted
/// strings (RFC 7239 values may quote a comma or a semicolon).
std::vector<std::string_view> split(std::string_view text, char separator) {
    std::vector<std::string_view> parts;
    bool quoted = false;
    size_t begin = 0;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '\\' && quoted) {
            ++i;
        } else if (text[i] == '"') {
            quoted = !quoted;
        } else if (text[i] == separator && !quoted) {
            parts.push_back(trimWhitespace(text.substr(begin, i - begin)));
            begin = i + 1;
        }
    }
    parts.push_back(trimWhitespace(text.substr(begin)));
    return parts;
}

std::string unquoted(std::string_view value) {
    if (value.size() < 2 || value.front() != '"' || value.back() != '"') return std::string(value);
    std::string out;
    for (size_t i = 1; i + 1 < value.size(); ++i) {
        if (value[i] == '\\' && i + 2 < value.size()) ++i;
        out += value[i];
    }
    return out;
}

bool namedAs(std::string_view name, std::string_view want) {
    if (name.size() != want.size()) return false;
    for (size_t i = 0; i < name.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(name[i])) != want[i]) return false;
    return true;
}

/// Every field of `name`, joined as one list (a header repeated is one list).
std::string joined(const Request& request, std::string_view name) {
    std::string all;
    for (auto [it, end] = request.equal_range(name); it != end; ++it) {
        if (!all.empty()) all += ',';
        all += std::string_view(it->value());
    }
    return all;
}

std::string lastValue(const Request& request, std::string_view name) {
    const std::string all = joined(request, name);
    return std::string(split(all, ',').back());
}

/// The address of a node value: "192.0.2.1", "192.0.2.1:4711", "[2001:db8::1]",
/// "[2001:db8::1]:4711" or a bare IPv6 literal; nothing for anything else.
std::optional<boost::asio::ip::address> nodeAddress(std::string_view node) {
    std::string_view host = node;
    if (node.substr(0, 1) == "[") {
        const size_t close = node.find(']');
        if (close == std::string_view::npos) return std::nullopt;
        const std::string_view rest = node.substr(close + 1);
        if (!rest.empty() && rest[0] != ':') return std::nullopt;
        host = node.substr(1, close - 1);
    } else if (std::count(node.begin(), node.end(), ':') == 1) {
        host = node.substr(0, node.find(':'));
    }
    boost::system::error_code ec;
    const auto address = boost::asio::ip::make_address(std::string(host), ec);
    if (ec || (node[0] == '[' && !address.is_v6())) return std::nullopt;
    return address;
}

/// The value of `name` in the last element of Forwarded (its last, should
/// the element repeat it), or nothing when the element has none.
std::optional<std::string> lastForwarded(const Request& request, std::string_view name) {
    // The views split() gives point into `all`, which outlives them.
    const std::string all = joined(request, "Forwarded");
    std::optional<std::string> value;
    for (std::string_view pair : split(split(all, ',').back(), ';')) {
        const size_t eq = pair.find('=');
        if (eq != std::string_view::npos && namedAs(trimWhitespace(pair.substr(0, eq)), name))
            value = unquoted(trimWhitespace(pair.substr(eq + 1)));
    }
    return value;
}

}  // namespace

ForwardedOrigin forwardedOrigin(const Request& request) {
    ForwardedOrigin o;
    o.proto = lastValue(request, "X-Forwarded-Proto");
    o.host = lastValue(request, "X-Forwarded-Host");
    if (auto proto = lastForwarded(request, "proto")) {
        o.proto = std::move(*proto);
        o.protoHeader = "Forwarded";
    }
    if (auto host = lastForwarded(request, "host")) {
        o.host = std::move(*host);
        o.hostHeader = "Forwarded";
    }
    return o;
}

std::optional<boost::asio::ip::address> forwardedFor(const Request& request) {
    const std::string node =
        lastForwarded(request, "for").value_or(lastValue(request, "X-Forwarded-For"));
    if (node.empty()) return std::nullopt;
    return nodeAddress(node);
}

}  // namespace mcvr::server
