// The coarse grid's preview: a grid of knots further apart that keeps to
// its knot budget, reproduces linear densities, round-trips through its
// section exactly, refuses damaged sections, and projects to a blurred
// likeness of the coarse image.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numeric>

#include "core/cloud/cloud_format.h"
#include "core/cloud/coarse_preview.h"
#include "core/image/image_metrics.h"
#include "core/render/coarse_projection.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

CloudHeader residualHeader(const SlabSource& volume, int factor, double mass = 1.0) {
    CloudHeader h;
    h.formatVersion = 3;
    h.volume = volume.info();
    h.residual = ResidualFields{};
    h.residual->factor = factor;
    h.residual->densityMass = mass;
    return h;
}

TEST(CoarsePreview, ReproducesALinearDensityAwayFromTheFarFaces) {
    const auto volume = test::makeVolume(
        61, 45, 33, [](int64_t i, int64_t j, int64_t k) { return float(1 + i + 2 * j + 3 * k); });
    const CoarseGrid grid = fitCoarseGrid(*volume, 2, CoarseFit::TentMean);
    const CoarseGrid preview = reduceCoarseGrid(grid, 8);
    ASSERT_EQ(preview.dims, (std::array<int64_t, 3>{9, 7, 5}));
    EXPECT_EQ(preview.factor, 8);
    // The knots next to the far faces mean the border knots of the grid,
    // whose own means are over fewer voxels.
    for (int64_t k = 1; k + 2 < preview.dims[2]; ++k)
        for (int64_t j = 1; j + 2 < preview.dims[1]; ++j)
            for (int64_t i = 1; i + 2 < preview.dims[0]; ++i) {
                const double exact = 1.0 + 8.0 * double(i + 2 * j + 3 * k);
                EXPECT_NEAR(preview.at(i, j, k), exact, exact / 128) << i << " " << j << " " << k;
            }
}

TEST(CoarsePreview, KeepsToItsKnotBudgetWithTheLeastSpacing) {
    const auto volume = test::makeLumpyVolume(130, 90, 70);
    for (int k : {2, 4, 8}) {
        const CoarseGrid grid = fitCoarseGrid(*volume, k, CoarseFit::TentMean);
        const int spacing = previewSpacing(grid);
        EXPECT_LE(reduceCoarseGrid(grid, spacing).knotCount(), kMaxPreviewKnots) << k;
        if (spacing > 2 * k) {
            EXPECT_GT(reduceCoarseGrid(grid, spacing / 2).knotCount(), kMaxPreviewKnots) << k;
        }
    }
    EXPECT_THROW(reduceCoarseGrid(fitCoarseGrid(*volume, 4, CoarseFit::TentMean), 6),
                 ArgumentError);
}

std::filesystem::path engineFile() {
    return std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr";
}

TEST(CoarsePreview, RoundTripsTheEnginesPreviewExactlyInAFewKilobytes) {
    const auto source = openVolume(engineFile());
    for (int k : {2, 4}) {
        const CoarseGrid grid = fitCoarseGrid(*source, k, CoarseFit::TentMean);
        const CloudHeader h = residualHeader(*source, k);
        const std::vector<uint8_t> section = encodePreviewSection(h, grid);
        EXPECT_EQ(loadLE32(section.data()), kCoarsePreviewMagic);
        EXPECT_LT(section.size(), 16000u) << k;
        const CoarseGrid back = decodePreviewSection(section, h, "the preview");
        const CoarseGrid expected = reduceCoarseGrid(grid, previewSpacing(grid));
        EXPECT_EQ(back.factor, expected.factor);
        EXPECT_EQ(back.dims, expected.dims);
        EXPECT_EQ(back.values, expected.values) << k;
    }
}

std::string decodeError(std::vector<uint8_t> section, const CloudHeader& h) {
    try {
        decodePreviewSection(section, h, "the preview");
    } catch (const CloudError& e) {
        return e.what();
    }
    return "";
}

TEST(CoarsePreview, DamagedSectionsAreRefused) {
    const auto volume = test::makeLumpyVolume(40, 36, 30);
    const CloudHeader h = residualHeader(*volume, 2);
    const std::vector<uint8_t> good =
        encodePreviewSection(h, fitCoarseGrid(*volume, 2, CoarseFit::TentMean));
    ASSERT_EQ(decodeError(good, h), "");
    std::vector<uint8_t> bad = good;
    bad[0] = 'X';
    EXPECT_NE(decodeError(bad, h).find("CPRV"), std::string::npos);
    bad = good;
    storeLE32(&bad[4], 6);
    EXPECT_NE(decodeError(bad, h).find("spacing of 6"), std::string::npos);
    storeLE32(&bad[4], 2);
    EXPECT_NE(decodeError(bad, h).find("spacing of 2"), std::string::npos);
    bad = good;
    storeLE32(&bad[8], 0x7fffffff);
    EXPECT_NE(decodeError(bad, h).find("claims"), std::string::npos);
    bad = good;
    bad[14] = uint8_t(bad[14] ^ 0x10);
    EXPECT_NE(decodeError(bad, h).find("CRC32C mismatch"), std::string::npos);
    EXPECT_NE(decodeError({good.begin(), good.end() - 5}, h).find("claims"), std::string::npos);
    EXPECT_NE(decodeError({good.begin(), good.begin() + 10}, h).find("shorter"), std::string::npos);
    CloudHeader plain = h;
    plain.residual.reset();
    EXPECT_NE(decodeError(good, plain).find("not residual"), std::string::npos);
    // Another spacing within the budget: the CRC covers the spacing too.
    bad = good;
    ASSERT_EQ(loadLE32(&bad[4]), 4u);
    storeLE32(&bad[4], 8);
    storeLE32(&bad[8], 100);
    bad.resize(kMinPreviewSectionBytes + 100);
    EXPECT_NE(decodeError(bad, h).find("CRC32C"), std::string::npos) << decodeError(bad, h);
}

TEST(CoarsePreview, ATooLargePreviewIsRefusedBeforeItIsInflated) {
    const auto big = test::makeVolume(300, 300, 300, [](int64_t, int64_t, int64_t) { return 0.f; });
    const CloudHeader h = residualHeader(*big, 2);
    std::vector<uint8_t> section(kMinPreviewSectionBytes, 0);
    storeLE32(&section[0], kCoarsePreviewMagic);
    storeLE32(&section[4], 4);
    EXPECT_NE(decodeError(section, h).find("more than the 8192 allowed"), std::string::npos);
}

// The preview's image is the coarse image blurred: near it in the mean,
// far nearer than no image at all.
TEST(CoarsePreview, ProjectsToALikenessOfTheCoarseImage) {
    const auto volume = readAll(*openVolume(engineFile()));
    const CoarseGrid grid = fitCoarseGrid(*volume, 2, CoarseFit::TentMean);
    const std::span<const float> v = volume->samples();
    const double mass = std::accumulate(v.begin(), v.end(), 0.0);
    const CloudHeader h = residualHeader(*volume, 2, mass);
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = 20;
    const ImageSize size{128, 128};
    const Camera camera(volume->info(), view, size);
    const std::vector<double> coarse = coarseProjection(grid, h, camera);
    const CoarseGrid preview = decodePreviewSection(encodePreviewSection(h, grid), h, "preview");
    const std::vector<double> shown = coarsePreviewProjection(preview, h, camera);
    const std::vector<float> shownF(shown.begin(), shown.end());
    const std::vector<float> black(shown.size(), 0.0f);
    const double sum = std::accumulate(shown.begin(), shown.end(), 0.0);
    EXPECT_NEAR(sum, std::accumulate(coarse.begin(), coarse.end(), 0.0), 0.02);
    const double off = rmsDifferenceGray(shownF, coarse, size);
    EXPECT_LT(off, 0.25 * rmsDifferenceGray(black, coarse, size)) << off;
}

}  // namespace
}  // namespace mcvr
