#pragma once
// The step both message parsers share: read a message's "type" and hand the
// object to the from_json of the variant alternative of that name. Internal
// to the protocol library.

#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "protocol/json_fields.h"
#include "protocol/limits.h"
#include "protocol/version.h"

namespace mcvr::protocol {

/// The wire name of message type M; each message file specializes it.
template <typename M>
struct MessageName;

/// A reader of message M that has checked its "type".
template <typename M>
ObjectReader messageReader(const json& j) {
    ObjectReader r(j, std::string(MessageName<M>::value) + " message");
    r.type(MessageName<M>::value);
    return r;
}

/// The start of message M's JSON: {"type": NAME}.
template <typename M>
json typedObject() {
    return {{"type", MessageName<M>::value}};
}

template <typename Variant>
std::string_view variantMessageType(const Variant& message) {
    return std::visit([](const auto& m) { return MessageName<std::decay_t<decltype(m)>>::value; },
                      message);
}

template <typename Variant, size_t... I>
Variant readAlternative(const json& j, std::string_view type, std::index_sequence<I...>) {
    Variant result;
    const bool found = ((type == MessageName<std::variant_alternative_t<I, Variant>>::value &&
                         (result = j.get<std::variant_alternative_t<I, Variant>>(), true)) ||
                        ...);
    if (!found) {
        std::string known;
        ((known += (I ? ", " : "") +
                   std::string(MessageName<std::variant_alternative_t<I, Variant>>::value)),
         ...);
        throw ProtocolError("unknown message type \"" + shownText(type) + "\"; protocol " +
                            supportedVersionsText() + " knows " + known);
    }
    return result;
}

/// Parses `text` (at most `maxBytes`) as one of the messages of `Variant`;
/// `what` ("client message") starts the errors that precede the type.
template <typename Variant>
Variant parseMessage(std::string_view text, uint32_t maxBytes, std::string_view what) {
    const json j = parseJsonText(text, maxBytes, what);
    ObjectReader r(j, std::string(what));
    const json& type = r.required("type");
    if (!type.is_string()) r.bad("type", type, "a message type name");
    return readAlternative<Variant>(j, type.get_ref<const std::string&>(),
                                    std::make_index_sequence<std::variant_size_v<Variant>>{});
}

template <typename Variant>
std::string serializeMessage(const Variant& message) {
    json j;
    std::visit([&j](const auto& m) { to_json(j, m); }, message);
    return dumpJson(j);
}

}  // namespace mcvr::protocol
