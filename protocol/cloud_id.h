#pragma once
// The identity of a cloud on the wire: the 128-bit content hash of its
// header (CloudHeader::contentHash), as 32 lower-case hex digits in JSON and
// as 16 bytes in a frame, most significant first (the order of the digits).

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace mcvr::protocol {

struct CloudId {
    std::array<uint8_t, 16> bytes{};

    /// Parses 32 lower-case hex digits; throws ProtocolError naming `field`
    /// and the text found otherwise.
    static CloudId fromHex(std::string_view hex, std::string_view field = "cloud id");
    /// Whether `hex` is 32 lower-case hex digits.
    static bool isValidHex(std::string_view hex);

    std::string hex() const;
    bool operator==(const CloudId&) const = default;
};

}  // namespace mcvr::protocol
