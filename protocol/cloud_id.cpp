#include "protocol/cloud_id.h"

#include "protocol/json_fields.h"
#include "protocol/protocol_error.h"

namespace mcvr::protocol {
namespace {

int hexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
}

}  // namespace

bool CloudId::isValidHex(std::string_view hex) {
    if (hex.size() != 32) return false;
    for (char c : hex)
        if (hexValue(c) < 0) return false;
    return true;
}

CloudId CloudId::fromHex(std::string_view hex, std::string_view field) {
    if (!isValidHex(hex))
        throw ProtocolError(std::string(field) + " is \"" + shownText(hex) +
                            "\"; expected 32 lower-case hex digits (a cloud's content hash)");
    CloudId id;
    for (size_t i = 0; i < id.bytes.size(); ++i)
        id.bytes[i] = static_cast<uint8_t>(hexValue(hex[2 * i]) << 4 | hexValue(hex[2 * i + 1]));
    return id;
}

std::string CloudId::hex() const {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string s(32, '0');
    for (size_t i = 0; i < bytes.size(); ++i) {
        s[2 * i] = kDigits[bytes[i] >> 4];
        s[2 * i + 1] = kDigits[bytes[i] & 15];
    }
    return s;
}

}  // namespace mcvr::protocol
