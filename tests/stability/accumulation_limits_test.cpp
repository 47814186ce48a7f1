// Accumulation limits: a pixel receiving more than 2^24 samples (where a
// float counter stops counting) and a cloud of more than 2^32 samples
// (where 32-bit counts and totals would wrap). Shown on the real counting
// path without drawing 2^32 samples: saved counts near the limits, then
// further blocks added.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/cloud/cloud_header.h"
#include "core/image/image_quantization.h"
#include "core/render/accumulator.h"
#include "core/util/error.h"
#include "tests/core/render/render_test_util.h"
#include "tests/stability/stability_support.h"

namespace mcvr {
namespace {

constexpr ImageSize kSize{4, 4};
constexpr int kU = 1, kV = 2;  // the pixel every sample of a block lands in

struct OnePixelBlock {
    CloudHeader header = test::testHeader(PositionEncoding::UNorm16);
    Camera camera{header.volume, ViewParams{}, kSize};
    test::Positions positions{PositionEncoding::UNorm16, {}, {}};

    explicit OnePixelBlock(uint64_t n) {
        const glm::dvec3 u = test::pixelCentre(header, camera, kU, kV);
        for (uint64_t k = 0; k < n; ++k) positions.push(header, u);
    }
};

size_t pixel(int u, int v) {
    return size_t(v * kSize.width + u);
}

TEST(AccumulationLimits, MoreThan2To24SamplesInOnePixelStayExact) {
    const OnePixelBlock block(uint64_t(1) << 20);
    Accumulator acc(kSize);
    const int repeats = 17;  // 17 * 2^20 = 2^24 + 2^20
    for (int r = 0; r < repeats; ++r) acc.add(block.header, block.positions.block(), block.camera);
    const uint64_t expected = uint64_t(repeats) << 20;
    // What a float counter does with the same increments: it stops at 2^24,
    // where adding 1 rounds back to the same value.
    float floatCount = 0.0f;
    for (uint64_t k = 0; k < expected; ++k) floatCount += 1.0f;
    test::report(
        "2^24 limit: %llu samples into one pixel: uint32 count %u, float count %.0f "
        "(short by %.0f)",
        (unsigned long long)expected, acc.counts()[pixel(kU, kV)], double(floatCount),
        double(expected) - double(floatCount));
    EXPECT_EQ(acc.counts()[pixel(kU, kV)], expected);
    EXPECT_EQ(acc.total(), expected);
    EXPECT_FALSE(acc.overflowed());
    EXPECT_EQ(floatCount, 16777216.0f);
    EXPECT_EQ(acc.intensity()[pixel(kU, kV)], 1.0f);
}

// Past 2^32 samples in total the total is 64-bit and exact; counts below
// 2^32 - 1 stay exact; a count that would pass it saturates and says so.
TEST(AccumulationLimits, MoreThan2To32SamplesInACloudAreCountedOrFlagged) {
    const uint64_t nearLimit = Accumulator::kMaxCount - 100;
    std::vector<uint32_t> counts(size_t(kSize.pixels()), 0);
    counts[pixel(0, 0)] = uint32_t(nearLimit);
    Accumulator acc = Accumulator::fromCounts(kSize, counts, nearLimit);
    const OnePixelBlock block(1000);
    acc.add(block.header, block.positions.block(), block.camera);
    acc.add(block.header, block.positions.block(), block.camera);
    EXPECT_EQ(acc.total(), nearLimit + 2000);
    EXPECT_GT(acc.total(), uint64_t(1) << 32);
    EXPECT_EQ(acc.counts()[pixel(kU, kV)], 2000u);
    EXPECT_EQ(acc.counts()[pixel(0, 0)], uint32_t(nearLimit));
    EXPECT_FALSE(acc.overflowed());

    // Now the pixel near the limit itself receives more than fits.
    counts.assign(counts.size(), 0);
    counts[pixel(kU, kV)] = uint32_t(nearLimit);
    Accumulator full = Accumulator::fromCounts(kSize, counts, nearLimit);
    full.add(block.header, block.positions.block(), block.camera);
    test::report(
        "2^32 limit: total %llu after adding 1000 to a pixel at 2^32 - 101: count %u "
        "(saturated), overflowed = %d",
        (unsigned long long)full.total(), full.counts()[pixel(kU, kV)], int(full.overflowed()));
    EXPECT_EQ(full.total(), nearLimit + 1000);
    EXPECT_EQ(full.counts()[pixel(kU, kV)], Accumulator::kMaxCount);
    EXPECT_TRUE(full.overflowed());
}

TEST(AccumulationLimits, EstimatesAndBudgetsPast2To32AreExact) {
    // I and the error estimate from 64-bit totals: counts 2^31 and 3 2^30
    // of M = 2^33 are exactly 1/4 and 3/8.
    std::vector<uint32_t> counts(size_t(kSize.pixels()), 0);
    counts[0] = uint32_t(1) << 31;
    counts[1] = uint32_t(3) << 30;
    const uint64_t m = uint64_t(1) << 33;
    const Accumulator acc = Accumulator::fromCounts(kSize, counts, m);
    EXPECT_EQ(acc.intensity()[0], 0.25f);
    EXPECT_EQ(acc.intensity()[1], 0.375f);
    const double variance = (0.25 * 0.75 + 0.375 * 0.625) / 16.0 / double(m);
    EXPECT_DOUBLE_EQ(estimatedRmsGray(acc), std::sqrt(variance) * 256 * 16 / 16.0);
    // Eq. 17 past 2^32: 16384^2 pixels at B = 1 ask (2^28 - 1) 2^16.
    EXPECT_EQ(samplesForOneGrayLevel({16384, 16384}, 1.0), ((uint64_t(1) << 28) - 1) << 16);
}

TEST(AccumulationLimits, HeadersCarryCountsPast2To32AndRefuseAbsurdOnes) {
    CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    h.volumeHash = "0123456789abcdef";
    h.totalMass = 1.0;
    h.sampleCount = (uint64_t(1) << 33) + 7;
    nlohmann::json j = h;
    const CloudHeader back = j.get<CloudHeader>();
    EXPECT_EQ(back.sampleCount, h.sampleCount);
    EXPECT_EQ(back.contentHash(), h.contentHash());
    j["sampleCount"] = (uint64_t(1) << 48) + 1;
    std::string message;
    try {
        (void)j.get<CloudHeader>();
    } catch (const CloudError& e) {
        message = e.what();
    }
    test::report("2^32 limit: header with 2^33 + 7 samples round-trips; 2^48 + 1 is refused: %s",
                 message.c_str());
    EXPECT_NE(message.find("sampleCount"), std::string::npos) << message;
    EXPECT_NE(message.find("2^48"), std::string::npos) << message;
}

}  // namespace
}  // namespace mcvr
