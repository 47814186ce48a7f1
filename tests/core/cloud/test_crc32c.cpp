// CRC-32C: the published check value and iSCSI vectors (RFC 3720, B.4), on
// both implementations; hardware and table paths agree on random data.

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <random>
#include <string_view>
#include <vector>

#include "core/util/crc32c.h"

namespace mcvr {
namespace {

std::span<const uint8_t> bytesOf(std::string_view s) {
    return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

struct Vector {
    std::vector<uint8_t> data;
    uint32_t crc;
};

std::vector<Vector> knownVectors() {
    std::vector<uint8_t> ascending(32), descending(32);
    std::iota(ascending.begin(), ascending.end(), uint8_t(0));
    std::iota(descending.rbegin(), descending.rend(), uint8_t(0));
    const auto check = bytesOf("123456789");
    return {
        {{}, 0x00000000u},
        {{check.begin(), check.end()}, 0xE3069283u},
        {std::vector<uint8_t>(32, 0x00), 0x8A9136AAu},
        {std::vector<uint8_t>(32, 0xFF), 0x62A8AB43u},
        {ascending, 0x46DD794Eu},
        {descending, 0x113FDB5Cu},
    };
}

TEST(Crc32c, KnownVectors) {
    for (const Vector& v : knownVectors()) {
        EXPECT_EQ(crc32c(v.data), v.crc) << v.data.size() << " bytes";
        EXPECT_EQ(crc32cPortable(v.data), v.crc) << v.data.size() << " bytes";
        if (crc32cHardwareAvailable()) {
            EXPECT_EQ(crc32cHardware(v.data), v.crc) << v.data.size() << " bytes";
        }
    }
}

TEST(Crc32c, HardwareMatchesPortableOnRandomData) {
    if (!crc32cHardwareAvailable()) GTEST_SKIP() << "this CPU or build has no SSE4.2";
    std::mt19937_64 rng(20030101);
    std::vector<uint8_t> data(70000);
    for (uint8_t& b : data) b = static_cast<uint8_t>(rng());
    // Odd offsets and lengths exercise the unaligned head and the byte tail.
    for (int trial = 0; trial < 400; ++trial) {
        const size_t offset = rng() % 64;
        const size_t length = trial < 100 ? size_t(trial) : rng() % (data.size() - 64);
        const uint32_t seed = trial % 3 == 0 ? 0u : static_cast<uint32_t>(rng());
        const std::span<const uint8_t> piece(data.data() + offset, length);
        ASSERT_EQ(crc32cHardware(piece, seed), crc32cPortable(piece, seed))
            << "offset " << offset << ", length " << length << ", seed " << seed;
    }
}

TEST(Crc32c, HardwareMatchesPortableAroundItsFoldingLengths) {
    // Long inputs are folded 64 bytes at a time from 256 bytes on, the rest
    // handed to the crc32 instruction.
    if (!crc32cHardwareAvailable()) GTEST_SKIP() << "this CPU or build has no SSE4.2";
    std::mt19937_64 rng(7);
    std::vector<uint8_t> data(8192 + 64);
    for (uint8_t& b : data) b = static_cast<uint8_t>(rng());
    for (const size_t base : {size_t(192), size_t(256), size_t(320), size_t(1024), size_t(8192)})
        for (const size_t length : {base - 1, base, base + 1, base + 8, base + 63}) {
            const std::span<const uint8_t> piece(data.data() + 5, length);
            for (const uint32_t seed : {0u, 0x12345678u, 0xFFFFFFFFu})
                ASSERT_EQ(crc32cHardware(piece, seed), crc32cPortable(piece, seed))
                    << "length " << length << ", seed " << seed;
        }
}

TEST(Crc32c, SeedContinuesACrc) {
    const auto text = bytesOf("The quick brown fox jumps over the lazy dog, twice over.");
    const uint32_t whole = crc32c(text);
    for (size_t split = 0; split <= text.size(); ++split) {
        EXPECT_EQ(crc32c(text.subspan(split), crc32c(text.first(split))), whole) << split;
        EXPECT_EQ(crc32cPortable(text.subspan(split), crc32cPortable(text.first(split))), whole);
    }
}

TEST(Crc32c, EverySingleBitFlipChangesTheCrc) {
    std::vector<uint8_t> data(100);
    std::mt19937 rng(5);
    for (uint8_t& b : data) b = static_cast<uint8_t>(rng());
    const uint32_t clean = crc32c(data);
    for (size_t bit = 0; bit < 8 * data.size(); ++bit) {
        data[bit / 8] ^= uint8_t(1u << (bit % 8));
        EXPECT_NE(crc32c(data), clean) << "bit " << bit;
        data[bit / 8] ^= uint8_t(1u << (bit % 8));
    }
}

}  // namespace
}  // namespace mcvr
