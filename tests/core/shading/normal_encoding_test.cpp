// The 16-bit octahedral normal code: every direction comes back within the
// encoding's angular bound, the axes stay exact, and the "no
// normal" flag is distinct from every unit vector's code.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/shading/normal_encoding.h"

namespace mcvr {
namespace {

double angleDeg(const glm::dvec3& a, const glm::dvec3& b) {
    return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

glm::dvec3 randomDirection(std::mt19937_64& rng) {
    std::normal_distribution<double> g;
    return glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
}

TEST(NormalEncoding, RoundTripStaysWithinTheAngularBound) {
    std::mt19937_64 rng(3);
    std::vector<double> errors;
    for (int i = 0; i < 200000; ++i) {
        const glm::dvec3 n = randomDirection(rng);
        const auto back = decodeOct16(encodeOct16(n));
        ASSERT_TRUE(back.has_value());
        EXPECT_NEAR(glm::length(*back), 1.0, 1e-12);
        errors.push_back(angleDeg(n, *back));
    }
    std::sort(errors.begin(), errors.end());
    double mean = 0.0;
    for (double e : errors) mean += e / double(errors.size());
    std::printf("oct16 round trip: mean %.3f, 99th percentile %.3f, max %.3f degrees\n", mean,
                errors[errors.size() * 99 / 100], errors.back());
    // 254 steps over [-1, 1] and the nearest of four codes: measured mean
    // 0.31 and maximum 0.63 degrees over these 200000 directions.
    EXPECT_LT(mean, 0.35);
    EXPECT_LT(errors.back(), 0.7);
}

TEST(NormalEncoding, AxesAreExact) {
    for (int a = 0; a < 3; ++a)
        for (double sign : {-1.0, 1.0}) {
            glm::dvec3 n(0.0);
            n[a] = sign;
            const auto back = decodeOct16(encodeOct16(n));
            ASSERT_TRUE(back);
            EXPECT_LT(glm::length(*back - n), 1e-12) << a << " " << sign;
        }
}

TEST(NormalEncoding, LengthDoesNotMatter) {
    const glm::dvec3 n(0.3, -0.4, 0.5);
    EXPECT_EQ(encodeOct16(n), encodeOct16(1e-30 * n));
    EXPECT_EQ(encodeOct16(n), encodeOct16(1e30 * n));
}

TEST(NormalEncoding, ZeroAndNonFiniteVectorsHaveNoNormal) {
    EXPECT_EQ(encodeOct16(glm::dvec3(0.0)), kNoNormal);
    EXPECT_EQ(encodeOct16(glm::dvec3(NAN, 0.0, 1.0)), kNoNormal);
    EXPECT_EQ(encodeOct16(glm::dvec3(INFINITY, 0.0, 1.0)), kNoNormal);
    EXPECT_FALSE(decodeOct16(kNoNormal));
}

TEST(NormalEncoding, NoUnitVectorUsesByte255AndThoseCodesDecodeToNothing) {
    std::mt19937_64 rng(5);
    for (int i = 0; i < 100000; ++i) {
        const uint16_t code = encodeOct16(randomDirection(rng));
        EXPECT_LE(code & 0xFF, kOctMaxCode);
        EXPECT_LE(code >> 8, kOctMaxCode);
    }
    for (int c = 0; c < 256; ++c) {
        EXPECT_FALSE(decodeOct16(uint16_t(255 | (c << 8))));
        EXPECT_FALSE(decodeOct16(uint16_t(c | (255 << 8))));
    }
}

TEST(NormalEncoding, BytesAreLittleEndianCodeHalves) {
    uint8_t bytes[2];
    storeOct16(bytes, 0x1234);
    EXPECT_EQ(bytes[0], 0x34);
    EXPECT_EQ(bytes[1], 0x12);
    EXPECT_EQ(loadOct16(bytes), 0x1234);
}

}  // namespace
}  // namespace mcvr
