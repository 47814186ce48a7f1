#include "core/image/image_quantization.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/render/accumulator.h"
#include "core/util/error.h"

namespace mcvr {
namespace {

TEST(Quantize, FloorsAndClampsAsEq15) {
    // 4 x 4 pixels, B = 1/16, L = 256: Q = min(255, floor(256 I)).
    const ImageSize size{4, 4};
    EXPECT_DOUBLE_EQ(grayScale(size), 256.0);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<float> i = {0.0f,         1 / 256.0f,    0.5f / 256,   1.999f / 256,
                                  100 / 256.0f, 254.99f / 256, 255 / 256.0f, 255.9f / 256,
                                  1.0f,         2.0f,          -0.1f,        nan,
                                  17.5f / 256,  0.999f / 256,  128 / 256.0f, 0.0f};
    const std::vector<uint8_t> expected = {0,   1,   0, 1, 100, 254, 255, 255,
                                           255, 255, 0, 0, 17,  0,   128, 0};
    EXPECT_EQ(quantize(i, size), expected);
}

TEST(Quantize, BrightnessAndLevelsScaleTheMapping) {
    const ImageSize size{2, 2};
    const std::vector<float> i = {0.25f, 0.1f, 0.0f, 0.65f};
    // L W H B = 16 * 4 * 0.5 = 32 with 16 levels: min(15, floor(32 I)).
    EXPECT_EQ(quantize(i, size, 0.5, 16), (std::vector<uint8_t>{8, 3, 0, 15}));
    EXPECT_THROW(quantize(i, size, 0.0), ArgumentError);
    EXPECT_THROW(quantize(i, size, 1.0 / 16, 257), ArgumentError);
    EXPECT_THROW(quantize(i, size, 1.0 / 16, 1), ArgumentError);
    EXPECT_THROW(quantize(i, {3, 2}), ArgumentError);
}

TEST(Quantize, FromCountsIsExactWhereFloatIntensityRoundsDown) {
    // 3 x 3 pixels: L W H B = 144, not a power of two, so c / M rounded to
    // float can land just below k / 144 and lose a level.
    const ImageSize size{3, 3};
    const uint64_t m = 144 * 1000;
    int floatLosses = 0;
    for (uint32_t k = 1; k < 144; ++k) {
        std::vector<uint32_t> counts(9, 0);
        counts[4] = k * 1000;  // exactly k / 144 of all samples: Q = k
        const Accumulator acc = Accumulator::fromCounts(size, counts, m);
        EXPECT_EQ(quantize(acc)[4], k);
        floatLosses += quantize(acc.intensity(), size)[4] != k;
    }
    // The counts overload is there for a reason: the float path does lose levels.
    EXPECT_GT(floatLosses, 0);
}

TEST(Quantize, FromCountsAgreesWithIntensityOnRandomImages) {
    std::mt19937 rng(3);
    std::uniform_int_distribution<uint32_t> count(0, 5000);
    const ImageSize size{16, 16};
    std::vector<uint32_t> counts(256);
    uint64_t total = 0;
    for (auto& c : counts) total += c = count(rng);
    const Accumulator acc = Accumulator::fromCounts(size, counts, total);
    const std::vector<uint8_t> exact = quantize(acc);
    const std::vector<uint8_t> viaFloat = quantize(acc.intensity(), size);
    int differ = 0;
    for (size_t i = 0; i < exact.size(); ++i) {
        EXPECT_LE(std::abs(int(exact[i]) - int(viaFloat[i])), 1);
        differ += exact[i] != viaFloat[i];
    }
    EXPECT_LE(differ, 2);
    EXPECT_EQ(quantize(Accumulator(size)), std::vector<uint8_t>(256, 0));
}

TEST(EstimatedRms, MatchesAHandComputation) {
    // Counts 1, 2, 3, 4 and 10 samples outside: M = 20, I = .05 .1 .15 .2.
    const Accumulator acc = Accumulator::fromCounts({2, 2}, {1, 2, 3, 4}, 20);
    const double meanVariance = (0.05 * 0.95 + 0.1 * 0.9 + 0.15 * 0.85 + 0.2 * 0.8) / 4 / 20;
    const double scale = 256.0 * 4 / 16;
    EXPECT_NEAR(estimatedRmsGray(acc), std::sqrt(meanVariance) * scale, 1e-12);
    EXPECT_NEAR(estimatedRmsGray(acc, 0.25, 128), std::sqrt(meanVariance) * 128 * 4 * 0.25, 1e-12);
    EXPECT_EQ(estimatedRmsGray(Accumulator({2, 2})), std::numeric_limits<double>::infinity());
}

TEST(SampleBudget, Eq17For256SquaredIsAbout16MSamples) {
    // (1/n - 1/n^2) n^2 B^2 L^2 with n = 65536, B = 1/16, L = 256:
    // (n - 1) * 65536 / 256 = 65535 * 256.
    EXPECT_EQ(samplesForOneGrayLevel({256, 256}), 16776960u);
    // The paper's approximation W H B^2 L^2 = 2^24 is 256 samples more.
    EXPECT_NEAR(double(samplesForOneGrayLevel({256, 256})), 16777216.0, 300.0);
    EXPECT_EQ(samplesForOneGrayLevel({512, 512}), 262143u * 256u);
    // Quadratic in B, and rounded up.
    EXPECT_EQ(samplesForOneGrayLevel({256, 256}, 1.0 / 8), 4u * 16776960u);
    EXPECT_EQ(samplesForOneGrayLevel({3, 1}, 0.1, 10), 2u);   // ceil(2 * 1) = 2
    EXPECT_EQ(samplesForOneGrayLevel({3, 1}, 0.11, 10), 3u);  // ceil(2 * 1.21) = 3
}

TEST(SampleBudget, MeetsOneGrayLevelForAUniformImage) {
    // At the budget the worst-case (uniform) image's expected RMS error,
    // sqrt(p (1 - p) / M) L W H B with p = 1 / (W H), is at most one level.
    const ImageSize size{64, 32};
    const uint64_t m = samplesForOneGrayLevel(size);
    const double p = 1.0 / double(size.pixels());
    const auto rms = [&](uint64_t n) {
        return std::sqrt(p * (1 - p) / double(n)) * grayScale(size);
    };
    EXPECT_LE(rms(m), 1.0 + 1e-12);
    EXPECT_GT(rms(m - 1), 1.0 + 5e-7);  // sqrt(524032 / 524031) = 1 + 9.5e-7
}

}  // namespace
}  // namespace mcvr
