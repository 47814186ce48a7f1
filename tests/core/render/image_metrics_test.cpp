#include "core/image/image_metrics.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/util/error.h"

namespace mcvr {
namespace {

TEST(ImageMetrics, RmsAndBiasOfKnownDifferences) {
    const ImageSize size{2, 2};
    const std::vector<double> ref = {0.1, 0.2, 0.3, 0.4};
    const std::vector<float> same = {0.1f, 0.2f, 0.3f, 0.4f};
    const double scale = 256.0 * 4 / 16;
    EXPECT_NEAR(rmsDifferenceGray(same, ref, size), 0.0, 1e-6);
    // Differences +d, -d, +d, -d: RMS d, bias 0.
    const double d = 1.0 / 64;
    const std::vector<float> alternating = {float(0.1 + d), float(0.2 - d), float(0.3 + d),
                                            float(0.4 - d)};
    EXPECT_NEAR(rmsDifferenceGray(alternating, ref, size), d * scale, 1e-5);
    EXPECT_NEAR(meanBiasGray(alternating, ref, size), 0.0, 1e-5);
    // A constant offset: RMS and bias both d.
    const std::vector<float> shifted = {float(0.1 + d), float(0.2 + d), float(0.3 + d),
                                        float(0.4 + d)};
    EXPECT_NEAR(rmsDifferenceGray(shifted, ref, size), d * scale, 1e-5);
    EXPECT_NEAR(meanBiasGray(shifted, ref, size), d * scale, 1e-5);
    // Two float images, and other display settings.
    EXPECT_NEAR(rmsDifferenceGray(shifted, std::span<const float>(same), size, 0.5, 16),
                d * 16 * 4 * 0.5, 1e-5);
    EXPECT_THROW(rmsDifferenceGray(same, ref, {4, 4}), ArgumentError);
    EXPECT_THROW(meanBiasGray(same, std::vector<double>(3), size), ArgumentError);
}

TEST(ImageMetrics, ZScoresAndPredictedRms) {
    const std::vector<double> ref = {0.25, 0.0, 0.0, 1.0};
    const std::vector<float> img = {0.3f, 0.0f, 0.01f, 0.9f};
    const std::vector<double> z = zScores(img, ref, 100);
    EXPECT_NEAR(z[0], (0.3 - 0.25) / std::sqrt(0.25 * 0.75 / 100), 1e-6);
    EXPECT_EQ(z[1], 0.0);
    EXPECT_EQ(z[2], std::numeric_limits<double>::infinity());
    EXPECT_EQ(z[3], -std::numeric_limits<double>::infinity());
    EXPECT_DOUBLE_EQ(fractionWithin(z, 2.0), 0.5);
    EXPECT_DOUBLE_EQ(fractionWithin({}, 2.0), 1.0);
    EXPECT_THROW(zScores(img, ref, 0), ArgumentError);
    EXPECT_THROW(zScores(img, std::vector<double>(5), 10), ArgumentError);

    const double mean = (0.25 * 0.75) / 4;
    EXPECT_NEAR(predictedRmsGray(ref, {2, 2}, 100), std::sqrt(mean / 100) * 64, 1e-12);
    EXPECT_THROW(predictedRmsGray(ref, {2, 2}, 0), ArgumentError);
}

/// The measures agree with the statistics they describe: a multinomial image
/// of M samples has RMS error near the prediction, z-scores near N(0, 1) and
/// bias near 0.
TEST(ImageMetrics, MonteCarloImagesMatchTheirPrediction) {
    const ImageSize size{32, 32};
    std::vector<double> p(1024);
    for (size_t i = 0; i < p.size(); ++i) p[i] = 1.0 + std::sin(0.1 * double(i)) + 0.01;
    double sum = 0;
    for (double v : p) sum += v;
    for (double& v : p) v /= sum;

    std::mt19937_64 rng(2024);
    std::discrete_distribution<int> pixel(p.begin(), p.end());
    const uint64_t m = 400000;
    std::vector<uint32_t> counts(p.size(), 0);
    for (uint64_t k = 0; k < m; ++k) ++counts[size_t(pixel(rng))];
    std::vector<float> img(p.size());
    for (size_t i = 0; i < p.size(); ++i) img[i] = float(double(counts[i]) / double(m));

    const double predicted = predictedRmsGray(p, size, m);
    const double rms = rmsDifferenceGray(img, p, size);
    // Over 1024 pixels the squared error's relative spread is about
    // sqrt(2 / 1024) = 4.4 %, so the RMS is within 10 % at many sigma.
    EXPECT_NEAR(rms / predicted, 1.0, 0.1);
    // Bias averages 1024 errors: its sd is about predicted / 32.
    EXPECT_LT(std::abs(meanBiasGray(img, p, size)), 5 * predicted / 32);
    const std::vector<double> z = zScores(img, p, m);
    // Two-sided 3-sigma: 0.27 % expected outside, i.e. about 3 of 1024.
    EXPECT_GT(fractionWithin(z, 3.0), 0.985);
    EXPECT_GT(fractionWithin(z, 1.0), 0.6);
    EXPECT_LT(fractionWithin(z, 1.0), 0.76);
}

}  // namespace
}  // namespace mcvr
