#include "core/util/crc32c.h"

#include <array>
#include <cassert>
#include <cstring>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <nmmintrin.h>
#define MCVR_CRC32C_SSE42 1
#endif

namespace mcvr {
namespace {

constexpr uint32_t kPolynomial = 0x82F63B78u;  // 0x1EDC6F41 bit-reversed

// Slice-by-8: table[s][b] is the CRC of byte b followed by s zero bytes, so
// eight table look-ups advance the CRC by eight bytes at once.
using SliceTables = std::array<std::array<uint32_t, 256>, 8>;

constexpr SliceTables makeTables() {
    SliceTables t{};
    for (uint32_t b = 0; b < 256; ++b) {
        uint32_t c = b;
        for (int bit = 0; bit < 8; ++bit) c = (c >> 1) ^ ((c & 1u) ? kPolynomial : 0u);
        t[0][b] = c;
    }
    for (size_t s = 1; s < 8; ++s)
        for (size_t b = 0; b < 256; ++b) t[s][b] = (t[s - 1][b] >> 8) ^ t[0][t[s - 1][b] & 0xFFu];
    return t;
}

constexpr SliceTables kTables = makeTables();

uint32_t loadLE32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

uint32_t updatePortable(uint32_t crc, const uint8_t* p, size_t n) {
    const auto& t = kTables;
    for (; n >= 8; n -= 8, p += 8) {
        const uint32_t lo = loadLE32(p) ^ crc;
        const uint32_t hi = loadLE32(p + 4);
        crc = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^
              t[3][hi & 0xFF] ^ t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
    }
    for (; n > 0; --n, ++p) crc = (crc >> 8) ^ t[0][(crc ^ *p) & 0xFF];
    return crc;
}

#ifdef MCVR_CRC32C_SSE42
__attribute__((target("sse4.2"))) uint32_t updateHardware(uint32_t crc, const uint8_t* p,
                                                          size_t n) {
    uint64_t c = crc;
    for (; n >= 8; n -= 8, p += 8) {
        uint64_t word;
        std::memcpy(&word, p, 8);  // x86 is little-endian, as the CRC expects
        c = _mm_crc32_u64(c, word);
    }
    uint32_t c32 = static_cast<uint32_t>(c);
    for (; n > 0; --n, ++p) c32 = _mm_crc32_u8(c32, *p);
    return c32;
}
#endif

}  // namespace

uint32_t crc32cPortable(std::span<const uint8_t> data, uint32_t seed) {
    return ~updatePortable(~seed, data.data(), data.size());
}

bool crc32cHardwareAvailable() {
#ifdef MCVR_CRC32C_SSE42
    static const bool available = __builtin_cpu_supports("sse4.2");
    return available;
#else
    return false;
#endif
}

uint32_t crc32cHardware(std::span<const uint8_t> data, uint32_t seed) {
    assert(crc32cHardwareAvailable());
#ifdef MCVR_CRC32C_SSE42
    return ~updateHardware(~seed, data.data(), data.size());
#else
    return crc32cPortable(data, seed);
#endif
}

uint32_t crc32c(std::span<const uint8_t> data, uint32_t seed) {
    return crc32cHardwareAvailable() ? crc32cHardware(data, seed) : crc32cPortable(data, seed);
}

}  // namespace mcvr
