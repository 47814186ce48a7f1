#include "server/net/policy/forwarded.h"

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

}  // namespace

ForwardedOrigin forwardedOrigin(const Request& request) {
    ForwardedOrigin o;
    o.proto = lastValue(request, "X-Forwarded-Proto");
    o.host = lastValue(request, "X-Forwarded-Host");
    // The views below point into `all`, which outlives them.
    const std::string all = joined(request, "Forwarded");
    const std::vector<std::string_view> elements = split(all, ',');
    for (std::string_view pair : split(elements.back(), ';')) {
        const size_t eq = pair.find('=');
        if (eq == std::string_view::npos) continue;
        const std::string_view name = trimWhitespace(pair.substr(0, eq));
        if (namedAs(name, "proto")) {
            o.proto = unquoted(trimWhitespace(pair.substr(eq + 1)));
            o.protoHeader = "Forwarded";
        } else if (namedAs(name, "host")) {
            o.host = unquoted(trimWhitespace(pair.substr(eq + 1)));
            o.hostHeader = "Forwarded";
        }
    }
    return o;
}

}  // namespace mcvr::server
