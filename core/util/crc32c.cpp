#include "core/util/crc32c.h"

#include <array>
#include <cassert>
#include <cstring>

#include "core/util/cpu_features.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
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
// Folding by carry-less multiplication (VPCLMULQDQ), for long inputs: the
// crc32 instruction issues one every three cycles on some processors. A
// 128-bit piece R of the message (bit k the coefficient of x^(127 - k)),
// followed by d more bits, contributes R x^d; with R = L x^64 + H (L the
// low quadword) that is L (x^(d+64) mod P) + H (x^d mod P), a 95-bit
// product each, which a carry-less multiply of the quadword by the
// constant x^(d+63) mod P (or x^(d-1)) gives: its product carries one
// factor x. So four 128-bit lanes fold 64 bytes at a time, the lanes then
// fold into one, and the crc32 instruction reduces it.

// x^n mod P (P = x^32 + 0x1EDC6F41), as a quadword whose bit j is the
// coefficient of x^(63 - j).
uint64_t powerModP(int n) {
    uint64_t r = 1;  // x^0, bit i the coefficient of x^i
    for (int i = 0; i < n; ++i) {
        r <<= 1;
        if (r >> 32) r ^= 0x11EDC6F41ull;
    }
    uint64_t q = 0;
    for (int d = 0; d < 32; ++d)
        if (r >> d & 1) q |= uint64_t(1) << (63 - d);
    return q;
}

struct FoldConstants {
    __m128i by128, by512;
};

const FoldConstants& foldConstants() {
    static const FoldConstants k{_mm_set_epi64x(int64_t(powerModP(127)), int64_t(powerModP(191))),
                                 _mm_set_epi64x(int64_t(powerModP(511)), int64_t(powerModP(575)))};
    return k;
}

#define MCVR_FOLD __attribute__((target("avx512f,avx512bw,vpclmulqdq,pclmul,sse4.2")))

// GCC 12 warns that its AVX-512 intrinsics read the undefined vector they
// start from, which the instructions never do.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

MCVR_FOLD inline __m512i fold512(__m512i r, __m512i k, __m512i data) {
    return _mm512_ternarylogic_epi64(_mm512_clmulepi64_epi128(r, k, 0x00),
                                     _mm512_clmulepi64_epi128(r, k, 0x11), data, 0x96);
}

MCVR_FOLD inline __m128i fold128(__m128i r, __m128i k, __m128i data) {
    return _mm_xor_si128(
        _mm_xor_si128(_mm_clmulepi64_si128(r, k, 0x00), _mm_clmulepi64_si128(r, k, 0x11)), data);
}

// The state after the multiple of 64 bytes at p (n >= 128), from state crc.
MCVR_FOLD uint32_t updateFolded(uint32_t crc, const uint8_t* p, size_t n) {
    const FoldConstants& c = foldConstants();
    __m512i r = _mm512_xor_si512(_mm512_loadu_si512(p),
                                 _mm512_zextsi128_si512(_mm_cvtsi32_si128(int(crc))));
    const __m512i k = _mm512_broadcast_i32x4(c.by512);
    for (size_t i = 64; i < n; i += 64) r = fold512(r, k, _mm512_loadu_si512(p + i));
    __m128i one = _mm512_castsi512_si128(r);
    one = fold128(one, c.by128, _mm512_extracti32x4_epi32(r, 1));
    one = fold128(one, c.by128, _mm512_extracti32x4_epi32(r, 2));
    one = fold128(one, c.by128, _mm512_extracti32x4_epi32(r, 3));
    const uint64_t lo = uint64_t(_mm_cvtsi128_si64(one)), hi = uint64_t(_mm_extract_epi64(one, 1));
    return uint32_t(_mm_crc32_u64(_mm_crc32_u64(0, lo), hi));
}

#pragma GCC diagnostic pop
#undef MCVR_FOLD

bool foldingAvailable() {
    static const bool available = __builtin_cpu_supports("avx512f") &&
                                  __builtin_cpu_supports("avx512bw") &&
                                  __builtin_cpu_supports("vpclmulqdq");
    return available;
}

__attribute__((target("sse4.2"))) uint32_t updateHardware(uint32_t crc, const uint8_t* p,
                                                          size_t n) {
    if (n >= 256 && foldingAvailable()) {
        const size_t folded = n / 64 * 64;
        crc = updateFolded(crc, p, folded);
        clearUpperVectorState();
        p += folded;
        n -= folded;
    }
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
