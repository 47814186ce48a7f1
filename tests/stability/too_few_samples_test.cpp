// Too few samples: far below the Eq. 17 budget the image is noisy, and the
// renderer says how noisy (its own estimate matches the error measured
// against the exact image) and warns that the budget is not met.

#include <cmath>
#include <regex>

#include <gtest/gtest.h>

#include "core/reference/axis_projection.h"
#include "core/render/image_quantization.h"
#include "server/offline/commands.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/stability/stability_support.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

std::unique_ptr<InMemoryVolume> blob() {
    return test::makeVolume(24, 24, 24, [](int64_t i, int64_t j, int64_t k) {
        const double r2 =
            (i - 11.5) * (i - 11.5) + (j - 12.0) * (j - 12.0) + (k - 11.0) * (k - 11.0);
        return float(std::exp(-r2 / 40.0) + 0.05);
    });
}

TEST(TooFewSamples, EstimatedErrorMatchesTheMeasuredOneAboveOneGrayLevel) {
    auto volume = blob();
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

// The warning and the printed estimate, through the command on a real file.
TEST(TooFewSamples, RenderWarnsAndPrintsTheNoise) {
    test::TempDir dir;
    auto volume = blob();
    const std::string path = (dir / "blob.nrrd").string(), png = (dir / "blob.png").string();
    test::writeNrrd(path, *volume);
    const test::CommandOutput few = test::runCommand(
        runRender, {"render", path, "-o", png, "--size", "32x32", "--samples", "4K"});
    ASSERT_EQ(few.status, 0);
    test::report("too few samples: render says: %s", few.err.c_str());
    EXPECT_NE(few.err.find("warning: 4096 samples are fewer than the"), std::string::npos)
        << few.err;
    EXPECT_NE(few.err.find("noise is reported above, not hidden"), std::string::npos);
    std::smatch m;
    const std::string out = few.out;
    ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(rms error\s+([0-9.]+) gray levels)")))
        << out;
    EXPECT_GT(std::stod(m[1].str()), 4.0) << out;

    const test::CommandOutput enough = test::runCommand(
        runRender, {"render", path, "-o", png, "--size", "32x32", "--samples", "auto"});
    ASSERT_EQ(enough.status, 0);
    EXPECT_EQ(enough.err.find("warning"), std::string::npos) << enough.err;
    ASSERT_TRUE(std::regex_search(enough.out, m, std::regex(R"(rms error\s+([0-9.]+) gray)")));
    test::report("too few samples: at Eq. 17's count the render estimates %s gray levels",
                 m[1].str().c_str());
    EXPECT_LT(std::stod(m[1].str()), 1.0) << enough.out;
}

}  // namespace
}  // namespace mcvr
