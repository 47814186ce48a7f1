#include "server/net/byte_range.h"

#include <charconv>

#include "server/net/http_message.h"

namespace mcvr::server {
namespace {

std::optional<uint64_t> number(std::string_view s) {
    uint64_t v = 0;
    if (s.empty()) return std::nullopt;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
    return v;
}

}  // namespace

RangeRequest parseRange(std::string_view header, uint64_t size) {
    using Kind = RangeRequest::Kind;
    header = trimWhitespace(header);
    constexpr std::string_view unit = "bytes=";
    if (header.substr(0, unit.size()) != unit) return {};
    const std::string_view spec = trimWhitespace(header.substr(unit.size()));
    if (spec.find(',') != std::string_view::npos) return {};
    const size_t dash = spec.find('-');
    if (dash == std::string_view::npos) return {};
    const std::string_view a = trimWhitespace(spec.substr(0, dash)),
                           b = trimWhitespace(spec.substr(dash + 1));
    if (a.empty()) {  // suffix: the last N bytes
        const auto n = number(b);
        if (!n) return {};
        if (*n == 0 || size == 0) return {Kind::Unsatisfiable, {}};
        const uint64_t length = std::min(*n, size);
        return {Kind::Partial, {size - length, length}};
    }
    const auto first = number(a);
    const auto last = b.empty() ? std::optional<uint64_t>(UINT64_MAX) : number(b);
    if (!first || !last || *last < *first) return {};
    if (*first >= size) return {Kind::Unsatisfiable, {}};
    const uint64_t end = std::min(*last, size - 1);
    return {Kind::Partial, {*first, end - *first + 1}};
}

}  // namespace mcvr::server
