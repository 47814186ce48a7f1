#pragma once
// Unit normals in 16 bits, the per-sample attribute "normal_oct16": the
// octahedral map folds the sphere onto the square [-1, 1]^2 (Meyer et al.
// 2010), whose two coordinates are stored in 8 bits each. The encoder picks
// the nearest of the four surrounding codes (Cigolle et al. 2014, "oct16P"),
// so the angular error stays under 0.65 degrees (0.31 on average).

#include <cstdint>
#include <optional>

#include <glm/vec3.hpp>

namespace mcvr {

/// Byte 0 of a stored normal is its x code, byte 1 its y code. A code c in
/// 0 .. 254 stands for c / 127 - 1, so that -1, 0 and +1 are exact and the
/// map's folds fall on codes.
inline constexpr int kOctMaxCode = 254;

/// Both bytes 255: "no normal", stored where the gradient is zero (flat or
/// empty space), where shading gives the ambient term alone. No unit vector
/// encodes to a code with a byte of 255.
inline constexpr uint16_t kNoNormal = 0xFFFF;

/// The code of `n` (need not be unit length): byte 0 | byte 1 << 8.
/// Returns kNoNormal for a zero or non-finite vector.
uint16_t encodeOct16(const glm::dvec3& n);

/// The unit vector of a code; nullopt for kNoNormal or any code with a byte
/// of 255.
std::optional<glm::dvec3> decodeOct16(uint16_t code);

/// The code from the two stored bytes of a sample.
inline uint16_t loadOct16(const uint8_t* bytes) {
    return static_cast<uint16_t>(bytes[0] | (bytes[1] << 8));
}

/// Stores a code as its two bytes.
inline void storeOct16(uint8_t* bytes, uint16_t code) {
    bytes[0] = static_cast<uint8_t>(code & 0xFF);
    bytes[1] = static_cast<uint8_t>(code >> 8);
}

}  // namespace mcvr
