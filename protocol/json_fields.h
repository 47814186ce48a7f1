#pragma once
// Strict reading of the JSON objects of control messages, shared by the
// message parsers: every field is looked up by name, checked for type and
// range, and any field the reader never asked for is an error naming it.
// Every failure is a ProtocolError whose text is plain ASCII, so that it can
// travel back to the peer inside an `error` message.

#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "protocol/protocol_error.h"

namespace mcvr::protocol {

using json = nlohmann::json;

/// `text` for a message: at most `maxBytes` bytes of it, bytes outside
/// printable ASCII escaped as \xNN.
std::string shownText(std::string_view text, size_t maxBytes = 60);
/// Whether every byte of `text` is printable ASCII (0x20 to 0x7e).
bool isPrintableAscii(std::string_view text);

/// `text` in double quotes.
std::string inQuotes(std::string_view text);
/// A JSON value for a message: compact, ASCII, at most 80 characters.
std::string shownJson(const json& value);

/// The wire names of an enumeration's values.
template <typename E, size_t N>
using NameTable = std::array<std::pair<E, std::string_view>, N>;

template <typename E, size_t N>
std::string_view nameIn(const NameTable<E, N>& table, E value) {
    for (const auto& [v, name] : table)
        if (v == value) return name;
    return "?";
}

/// Every name of `table`, quoted and comma-separated, for messages.
template <typename E, size_t N>
std::string namesIn(const NameTable<E, N>& table) {
    std::string s;
    for (const auto& [v, name] : table) s += (s.empty() ? "" : ", ") + inQuotes(name);
    return s;
}

/// The value called `name`; throws ProtocolError naming `what` and listing
/// the known names otherwise.
template <typename E, size_t N>
E valueIn(const NameTable<E, N>& table, std::string_view name, std::string_view what) {
    for (const auto& [v, n] : table)
        if (n == name) return v;
    throw ProtocolError("unknown " + std::string(what) + " " + inQuotes(shownText(name)) +
                        "; expected one of " + namesIn(table));
}

/// Parses one control message. Checks the size against `maxBytes` before
/// parsing and the nesting depth against kMaxJsonDepth while parsing;
/// `what` ("client message") starts every error.
json parseJsonText(std::string_view text, uint32_t maxBytes, std::string_view what);

/// JSON text of a message; invalid UTF-8 in a string becomes U+FFFD rather
/// than an exception, so that any message can be sent.
std::string dumpJson(const json& value);

/// Reads the fields of one JSON object; `where` names it in errors
/// ("stream message"), `prefix` is the path of nested objects ("cloud.").
class ObjectReader {
  public:
    ObjectReader(const json& object, std::string where, std::string prefix = "");

    const json& required(std::string_view key);
    const json* optional(std::string_view key);

    /// Non-negative integers within [lo, hi].
    uint64_t count(std::string_view key, uint64_t lo, uint64_t hi);
    uint64_t count(std::string_view key, uint64_t lo, uint64_t hi, uint64_t fallback);
    /// Finite numbers within [lo, hi].
    double number(std::string_view key, double lo, double hi);
    double number(std::string_view key, double lo, double hi, double fallback);
    /// Strings of at most `maxBytes` bytes.
    std::string text(std::string_view key, uint32_t maxBytes);
    /// Strings of at most `maxBytes` bytes of printable ASCII (names that
    /// end up in log lines).
    std::string asciiText(std::string_view key, uint32_t maxBytes);
    /// A string turned into a value by `parse`, which throws an mcvr::Error
    /// for names it does not know; `expected` lists them for the message.
    template <typename Parse>
    auto name(std::string_view key, Parse parse, std::string_view expected) {
        const json& v = required(key);
        if (v.is_string()) {
            try {
                return parse(v.get<std::string>());
            } catch (const Error&) {
            }
        }
        bad(key, v, expected);
    }
    /// A nested object, read by a reader of its own.
    ObjectReader object(std::string_view key);
    /// Checks that the "type" field is `type`.
    void type(std::string_view type);

    /// Throws for the first field no call above asked for.
    void finish() const;

    /// Throws "WHERE: field "PREFIXKEY" is VALUE; expected EXPECTED".
    [[noreturn]] void bad(std::string_view key, const json& value, std::string_view expected) const;
    /// Throws "WHERE: WHAT" (for rules across fields).
    [[noreturn]] void fail(const std::string& what, ErrorCode code = ErrorCode::BadMessage) const;

    const json& value() const { return object_; }

  private:
    std::string path(std::string_view key) const { return prefix_ + std::string(key); }

    const json& object_;
    std::string where_;
    std::string prefix_;
    std::set<std::string, std::less<>> asked_;
};

}  // namespace mcvr::protocol
