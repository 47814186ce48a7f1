#include "server/net/request_target.h"

#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

int hexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

[[noreturn]] void badTarget(const std::string& message) {
    throw HttpError(ApiError::BadTarget, message);
}

std::string checkedSegment(std::string_view raw) {
    std::string s = percentDecode(raw, false);
    if (s == "." || s == "..")
        badTarget("the path has a dot segment ('" + std::string(raw) +
                  "'): names may not step outside their folder");
    if (s.find_first_of(std::string_view("/\\\0", 3)) != std::string::npos)
        badTarget("the path segment '" + std::string(raw) +
                  "' decodes to a slash, backslash or NUL, which no name may hold");
    return s;
}

void addParameter(RequestTarget& t, std::string_view pair) {
    if (pair.empty()) return;
    const size_t eq = pair.find('=');
    std::string key = percentDecode(pair.substr(0, eq), true);
    std::string value =
        eq == std::string_view::npos ? "" : percentDecode(pair.substr(eq + 1), true);
    if (!t.query.emplace(key, std::move(value)).second)
        throw HttpError(ApiError::BadParameter, "the query parameter '" + key + "' is given twice");
}

}  // namespace

std::string percentDecode(std::string_view text, bool plusIsSpace) {
    std::string out;
    out.reserve(text.size());
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '+' && plusIsSpace) {
            out += ' ';
        } else if (c != '%') {
            out += c;
        } else {
            const int hi = i + 2 < text.size() ? hexValue(text[i + 1]) : -1;
            const int lo = hi >= 0 ? hexValue(text[i + 2]) : -1;
            if (lo < 0) badTarget("malformed percent escape in '" + std::string(text) + "'");
            out += char(hi * 16 + lo);
            i += 2;
        }
    }
    return out;
}

std::string percentEncodeSegment(std::string_view text) {
    static constexpr std::string_view kPlain = "-._~!$&'()*+,;=:";
    static constexpr char kHex[] = "0123456789ABCDEF";
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        const bool alnum =
            (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
        if (alnum || kPlain.find(c) != std::string_view::npos) {
            out += c;
        } else {
            out += '%';
            out += kHex[byte >> 4];
            out += kHex[byte & 15];
        }
    }
    return out;
}

std::string_view targetPath(std::string_view target) {
    return target.substr(0, target.find('?'));
}

RequestTarget parseTarget(std::string_view target) {
    if (target.empty() || target.front() != '/')
        badTarget("the request target must be a path starting with '/'");
    RequestTarget t;
    const std::string_view path = targetPath(target);
    for (size_t begin = 1; begin <= path.size();) {
        size_t end = path.find('/', begin);
        if (end == std::string_view::npos) end = path.size();
        t.segments.push_back(checkedSegment(path.substr(begin, end - begin)));
        begin = end + 1;
    }
    if (path.size() > 1 && t.segments.back().empty()) t.segments.pop_back();  // trailing '/'
    if (path.size() == 1) t.segments.clear();
    if (path.size() < target.size()) {
        std::string_view query = target.substr(path.size() + 1);
        for (size_t begin = 0; begin <= query.size();) {
            size_t end = query.find('&', begin);
            if (end == std::string_view::npos) end = query.size();
            addParameter(t, query.substr(begin, end - begin));
            begin = end + 1;
        }
    }
    return t;
}

}  // namespace mcvr::server
