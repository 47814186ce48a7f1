// Too few samples: far below the Eq. 17 budget the image is noisy, and the
// renderer says how noisy: its own estimate matches the error measured
// against the exact image. (The warning render prints is tested through
// the command in stability_commands_test.cpp.)

#include <cmath>

#include <gtest/gtest.h>

#include "core/image/image_quantization.h"
#include "core/reference/axis_projection.h"
#include "tests/stability/stability_support.h"

namespace mcvr {
namespace {

TEST(TooFewSamples, EstimatedErrorMatchesTheMeasuredOneAboveOneGrayLevel) {
    auto volume = test::smoothBlob();
    const ImageSize size{32, 32};
    const uint64_t budget = samplesForOneGrayLevel(size);  // 261,888
    const uint64_t m = 4096;                               // 1/64 of it
    const Camera camera = test::axisCamera(volume->info(), size);
    const std::vector<double> exact = exactAxisImage(*volume, KernelType::Tent, camera);
    const Accumulator acc = test::renderCloud(test::sampleCloud(*volume, m, 7), camera);
    const test::Comparison c = test::compareWithReference(acc, exact);
    test::report(
        "too few samples: M = %llu of Eq. 17's %llu at 32x32: measured %.2f, estimated "
        "%.2f, predicted %.2f gray levels RMS (sd of measured / predicted %.3f)",
        (unsigned long long)m, (unsigned long long)budget, c.rmsGray, estimatedRmsGray(acc),
        c.predictedGray, c.rmsRatioSd);
    // With every sample in the frame mean p is 1 / (W H), so the prediction
    // is L B sqrt(W H / M) = 8 gray levels here; far over one.
    EXPECT_GT(c.rmsGray, 4.0);
    // Four sd of the measured error's noise; the estimate carries noise of
    // its own of about the same size, hence sqrt(2) more for their ratio.
    EXPECT_NEAR(c.rmsGray / c.predictedGray, 1.0, 4 * c.rmsRatioSd);
    EXPECT_NEAR(estimatedRmsGray(acc) / c.rmsGray, 1.0, 4 * std::sqrt(2.0) * c.rmsRatioSd);
    EXPECT_DOUBLE_EQ(estimatedRmsGray(acc), c.estimatedGray);
}

}  // namespace
}  // namespace mcvr
