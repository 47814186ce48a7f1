#include "protocol/json_fields.h"

#include <cmath>
#include <cstdio>

#include "core/util/nested_json.h"
#include "protocol/limits.h"

namespace mcvr::protocol {
namespace {

std::string numberText(double x) {
    char s[32];
    std::snprintf(s, sizeof s, "%g", x);
    return s;
}

std::string rangeText(uint64_t lo, uint64_t hi) {
    return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

std::string rangeText(double lo, double hi) {
    return "a number in [" + numberText(lo) + ", " + numberText(hi) + "]";
}

// JSON text parses non-negative integers as unsigned; objects built in code
// may hold signed ones.
std::optional<uint64_t> asUnsigned(const json& v) {
    if (v.is_number_unsigned()) return v.get<uint64_t>();
    if (v.is_number_integer() && v.get<int64_t>() >= 0) return uint64_t(v.get<int64_t>());
    return std::nullopt;
}

}  // namespace

std::string shownText(std::string_view text, size_t maxBytes) {
    std::string s;
    for (size_t i = 0; i < text.size() && i < maxBytes; ++i) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c >= 0x20 && c < 0x7f && c != '\\') {
            s += char(c);
        } else {
            char e[5];
            std::snprintf(e, sizeof e, "\\x%02x", c);
            s += e;
        }
    }
    if (text.size() > maxBytes) s += "...";
    return s;
}

bool isPrintableAscii(std::string_view text) {
    for (char c : text)
        if (c < 0x20 || c > 0x7e) return false;
    return true;
}

std::string inQuotes(std::string_view text) {
    // Appending, rather than "\"" + std::string(text), also keeps GCC 12's
    // -Wrestrict from a false alarm (its bug 105329).
    std::string s;
    s.reserve(text.size() + 2);
    s += '"';
    s += text;
    s += '"';
    return s;
}

std::string shownJson(const json& value) {
    const std::string s = value.dump(-1, ' ', true, json::error_handler_t::replace);
    return s.size() <= 80 ? s : s.substr(0, 77) + "...";
}

json parseJsonText(std::string_view text, uint32_t maxBytes, std::string_view what) {
    if (text.size() > maxBytes)
        throw ProtocolError(std::string(what) + " of " + std::to_string(text.size()) +
                                " bytes exceeds the limit of " + std::to_string(maxBytes) +
                                " bytes",
                            ErrorCode::LimitExceeded);
    try {
        return parseNestedJson(text, kMaxJsonDepth);
    } catch (const JsonTooDeep&) {
        throw ProtocolError(std::string(what) + " nests arrays and objects deeper than " +
                            std::to_string(kMaxJsonDepth) + " levels");
    } catch (const json::exception& e) {
        throw ProtocolError(std::string(what) + " is not valid JSON: " + shownText(e.what(), 300));
    }
}

std::string dumpJson(const json& value) {
    return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

ObjectReader::ObjectReader(const json& object, std::string where, std::string prefix)
    : object_(object), where_(std::move(where)), prefix_(std::move(prefix)) {
    if (!object_.is_object())
        fail(prefix_.empty() ? "expected a JSON object, found " + shownJson(object_)
                             : "field \"" + prefix_.substr(0, prefix_.size() - 1) + "\" is " +
                                   shownJson(object_) + "; expected a JSON object");
}

const json& ObjectReader::required(std::string_view key) {
    const json* v = optional(key);
    if (!v) fail("required field \"" + path(key) + "\" is missing");
    return *v;
}

const json* ObjectReader::optional(std::string_view key) {
    asked_.emplace(key);
    const auto it = object_.find(std::string(key));
    return it == object_.end() ? nullptr : &*it;
}

uint64_t ObjectReader::count(std::string_view key, uint64_t lo, uint64_t hi) {
    const json& v = required(key);
    const std::optional<uint64_t> x = asUnsigned(v);
    if (!x || *x < lo || *x > hi) bad(key, v, rangeText(lo, hi));
    return *x;
}

uint64_t ObjectReader::count(std::string_view key, uint64_t lo, uint64_t hi, uint64_t fallback) {
    return optional(key) ? count(key, lo, hi) : fallback;
}

double ObjectReader::number(std::string_view key, double lo, double hi) {
    const json& v = required(key);
    if (!v.is_number()) bad(key, v, rangeText(lo, hi));
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) bad(key, v, rangeText(lo, hi));
    return x;
}

double ObjectReader::number(std::string_view key, double lo, double hi, double fallback) {
    return optional(key) ? number(key, lo, hi) : fallback;
}

std::string ObjectReader::text(std::string_view key, uint32_t maxBytes) {
    const json& v = required(key);
    if (!v.is_string()) bad(key, v, "a string");
    const auto& s = v.get_ref<const std::string&>();
    if (s.size() > maxBytes)
        fail("field \"" + path(key) + "\" holds " + std::to_string(s.size()) +
                 " bytes; the limit is " + std::to_string(maxBytes),
             ErrorCode::LimitExceeded);
    return s;
}

std::string ObjectReader::asciiText(std::string_view key, uint32_t maxBytes) {
    std::string s = text(key, maxBytes);
    if (!isPrintableAscii(s)) bad(key, required(key), "a name of printable ASCII characters");
    return s;
}

ObjectReader ObjectReader::object(std::string_view key) {
    return ObjectReader(required(key), where_, path(key) + ".");
}

void ObjectReader::type(std::string_view type) {
    const json& v = required("type");
    if (!v.is_string() || v.get_ref<const std::string&>() != type) bad("type", v, inQuotes(type));
}

void ObjectReader::finish() const {
    for (const auto& [key, v] : object_.items())
        if (!asked_.contains(key)) {
            std::string known;
            for (const auto& k : asked_) known += (known.empty() ? "" : ", ") + k;
            fail("unknown field \"" + shownText(path(key)) + "\" (known fields: " + known + ")");
        }
}

void ObjectReader::bad(std::string_view key, const json& value, std::string_view expected) const {
    fail("field \"" + path(key) + "\" is " + shownJson(value) + "; expected " +
         std::string(expected));
}

void ObjectReader::fail(const std::string& what, ErrorCode code) const {
    throw ProtocolError(where_ + ": " + what, code);
}

}  // namespace mcvr::protocol
