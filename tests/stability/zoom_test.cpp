// Zoom: the paper's method keeps its samples where the volume is, so a
// zoomed window receives only the share of them that falls inside it. At
// the same M the samples per pixel fall by zoom^2 and each pixel's relative
// error grows by zoom; the renderer reports the samples that land in the
// image and the Eq. 17 count the view needs.

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "core/image/image_quantization.h"
#include "core/reference/axis_projection.h"
#include "core/render/view_budget.h"
#include "tests/stability/stability_support.h"

namespace mcvr {
namespace {

struct ZoomedImage {
    std::vector<double> exact;
    Accumulator acc;
    double share = 0;  ///< exact share of the mass inside the window
};

ZoomedImage renderAt(InMemoryVolume& volume, const PointCloud& cloud, ImageSize size, double zoom) {
    const Camera camera = test::axisCamera(volume.info(), size, 0, 0, zoom);
    ZoomedImage z{exactAxisImage(volume, KernelType::Tent, camera),
                  test::renderCloud(cloud, camera)};
    z.share = std::accumulate(z.exact.begin(), z.exact.end(), 0.0);
    return z;
}

// Pixels whose reference is within 1 % of the image's largest: the flat
// inside of the cube's projection.
std::vector<bool> flatPixels(const std::vector<double>& exact) {
    const double top = *std::max_element(exact.begin(), exact.end());
    std::vector<bool> keep(exact.size());
    for (size_t i = 0; i < exact.size(); ++i) keep[i] = exact[i] >= 0.99 * top;
    return keep;
}

double relativeRms(const Accumulator& acc, const std::vector<double>& exact,
                   const std::vector<bool>& keep, double* predicted) {
    const std::vector<float> image = acc.intensity();
    double sum = 0, expected = 0;
    size_t n = 0;
    for (size_t i = 0; i < image.size(); ++i) {
        if (!keep[i]) continue;
        const double d = (image[i] - exact[i]) / exact[i];
        sum += d * d;
        expected += (1.0 - exact[i]) / (exact[i] * double(acc.total()));  // Eq. 13 / p^2
        ++n;
    }
    *predicted = std::sqrt(expected / double(n));
    return std::sqrt(sum / double(n));
}

TEST(Zoom, ErrorGrowsAsTheTheoryOfEq13And15Says) {
    auto volume = test::uniformCube();
    const ImageSize size{32, 32};
    const uint64_t m = 1 << 20;
    const PointCloud cloud = test::sampleCloud(*volume, m, 11);
    ZoomedImage one = renderAt(*volume, cloud, size, 1.0);
    ZoomedImage eight = renderAt(*volume, cloud, size, 8.0);

    // Gray levels at a fixed brightness: the error's square is
    // (L W H B)^2 mean p (1 - p) / M, and with every p small mean p is the
    // share in the window over W H, so the ratio is sqrt(share8 / share1).
    const test::Comparison c1 = test::compareWithReference(one.acc, one.exact);
    const test::Comparison c8 = test::compareWithReference(eight.acc, eight.exact);
    const double theory = std::sqrt(eight.share / one.share);
    test::report("zoom: shares in the window %.4f (zoom 1) and %.4f (zoom 8, 3/64 = %.4f)",
                 one.share, eight.share, 3.0 / 64);
    test::report(
        "zoom: RMS at B = 1/16: zoom 1 %.3f, zoom 8 %.3f gray levels, ratio %.3f "
        "(theory sqrt(share8 / share1) = %.3f, Eq. 13 from the references %.3f)",
        c1.rmsGray, c8.rmsGray, c8.rmsGray / c1.rmsGray, theory,
        c8.predictedGray / c1.predictedGray);
    EXPECT_NEAR(c8.predictedGray / c1.predictedGray / theory, 1.0, 0.01);
    EXPECT_NEAR(c1.rmsGray / c1.predictedGray, 1.0, 4 * c1.rmsRatioSd);
    EXPECT_NEAR(c8.rmsGray / c8.predictedGray, 1.0, 4 * c8.rmsRatioSd);
    EXPECT_NEAR((c8.rmsGray / c1.rmsGray) / theory, 1.0,
                4 * std::hypot(c1.rmsRatioSd, c8.rmsRatioSd));
    // At B Z^2, which shows zoom 8 at the gray levels of zoom 1, the same
    // error is Z^2 times as many gray levels.
    test::report(
        "zoom: at B = 64/16 (zoom 1's gray levels) zoom 8 errs %.2f gray levels, %.1f "
        "times zoom 1",
        64 * c8.rmsGray, 64 * c8.rmsGray / c1.rmsGray);

    // Per pixel, on the flat part: relative error 1 / sqrt(M p), and p falls
    // by Z^2 = 64, so the relative error grows by Z = 8.
    double predicted1 = 0, predicted8 = 0;
    const double rel1 = relativeRms(one.acc, one.exact, flatPixels(one.exact), &predicted1);
    const double rel8 = relativeRms(eight.acc, eight.exact, flatPixels(eight.exact), &predicted8);
    test::report(
        "zoom: relative RMS error per flat pixel: zoom 1 %.4f, zoom 8 %.4f, ratio %.2f "
        "(theory: zoom = 8; Eq. 13 from the references %.2f)",
        rel1, rel8, rel8 / rel1, predicted8 / predicted1);
    EXPECT_NEAR(predicted8 / predicted1 / 8.0, 1.0, 0.02);
    // Zoom 1 has ~200 flat pixels of ~3000 samples, zoom 8 ~1000 of ~50:
    // the two roots have relative sds of ~5 % and ~2 %; 0.2 is over 3.5 sd.
    EXPECT_NEAR(rel8 / rel1 / 8.0, 1.0, 0.2);
}

TEST(Zoom, BudgetCountsTheSamplesInTheImage) {
    auto volume = test::uniformCube();
    const ImageSize size{32, 32};
    const uint64_t m = 1 << 20;
    const PointCloud cloud = test::sampleCloud(*volume, m, 12);
    const ZoomedImage eight = renderAt(*volume, cloud, size, 8.0);
    const Camera camera = test::axisCamera(volume->info(), size, 0, 0, 8.0);
    const ViewBudget b = viewBudget(eight.acc, volume->info(), camera);
    // Binomial(M, share): within 5 sd.
    const double sd = std::sqrt(double(m) * eight.share * (1 - eight.share));
    EXPECT_NEAR(double(b.samplesInImage), double(m) * eight.share, 5 * sd);
    EXPECT_EQ(b.samples, m);
    EXPECT_DOUBLE_EQ(b.fractionInImage, double(b.samplesInImage) / double(m));
    EXPECT_EQ(b.samplesNeeded, samplesForOneGrayLevelInView(size, b.fractionInImage));
    test::report(
        "zoom: %llu of %llu samples land in the zoom-8 image (%.2f %%); it needs %llu "
        "at B = 1/16 and %llu at B = 4, against Eq. 17's %llu at zoom 1",
        (unsigned long long)b.samplesInImage, (unsigned long long)m, 100 * b.fractionInImage,
        (unsigned long long)b.samplesNeeded,
        (unsigned long long)samplesForOneGrayLevelInView(size, b.fractionInImage, 4.0),
        (unsigned long long)samplesForOneGrayLevel(size));
}

// The view inside the cube is a uniform image, Eq. 17's worst case: at the
// count the view is said to need, the measured error is one gray level.
TEST(Zoom, TheCountAViewNeedsReachesOneGrayLevel) {
    auto volume = test::uniformCube();
    const ImageSize size{16, 16};
    const double zoom = 4, brightness = kDefaultBrightness * zoom * zoom;
    const Camera camera = test::axisCamera(volume->info(), size, 0, 0, zoom);
    const std::vector<double> exact = exactAxisImage(*volume, KernelType::Tent, camera);
    const double share = std::accumulate(exact.begin(), exact.end(), 0.0);
    const uint64_t needed = samplesForOneGrayLevelInView(size, share, brightness);
    const Accumulator acc = test::renderCloud(test::sampleCloud(*volume, needed, 13), camera);
    const test::Comparison c = test::compareWithReference(acc, exact, brightness);
    test::report(
        "zoom: 16x16 at zoom 4, B = 1 (zoom 1's gray levels): %llu samples needed "
        "(Eq. 17 at zoom 1: %llu; samplesForZoomedImage: %llu), measured %.3f gray "
        "levels RMS",
        (unsigned long long)needed, (unsigned long long)samplesForOneGrayLevel(size),
        (unsigned long long)samplesForZoomedImage(size, zoom), c.rmsGray);
    EXPECT_NEAR(c.rmsGray, 1.0, 4 * c.rmsRatioSd);
    // samplesForZoomedImage budgets the whole 64x64 image this view is part
    // of; the cube fills a third of it, so a window on the cube's middle
    // holds share * Z^2 = 3 times its share of the samples and needs that
    // many times more.
    EXPECT_NEAR(double(needed) / double(samplesForZoomedImage(size, zoom)), share * zoom * zoom,
                0.01);
}

}  // namespace
}  // namespace mcvr
