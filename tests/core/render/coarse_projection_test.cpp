// The fast coarse projection against the slow exact one (the numerical
// reference through the fine reconstruction of g): to rounding with the same
// pixel rule on small volumes, every factor, orthographic and perspective, a
// camera inside the volume and zoom 8; and with its default rule within 0.1
// gray of the reference at 512^2 on the engine at K = 4.

#include <gtest/gtest.h>

#include <filesystem>

#include "core/render/coarse_projection.h"
#include "core/render/image_metrics.h"
#include "core/render/residual_film.h"
#include "core/util/error.h"
#include "core/volume/open_volume.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

std::unique_ptr<InMemoryVolume> makeLumpyVolume(int64_t nx, int64_t ny, int64_t nz,
                                                glm::dvec3 spacing = glm::dvec3(1.0)) {
    return test::makeVolume(
        nx, ny, nz,
        [=](int64_t i, int64_t j, int64_t k) {
            const uint32_t h =
                uint32_t(i * 73856093) ^ uint32_t(j * 19349663) ^ uint32_t(k * 83492791);
            return float(10 + (i * 3 + j * 5 + k * 7) % 23 + h % 13);
        },
        spacing);
}

/// A residual cloud's header for `volume` and `grid`, its samples not needed.
CloudHeader residualHeader(const InMemoryVolume& volume, const CoarseGrid& grid) {
    CloudHeader header;
    header.volume = volume.info();
    header.formatVersion = 3;
    ResidualFields r;
    r.factor = grid.factor;
    for (const float v : volume.samples()) r.densityMass += v;
    header.residual = r;
    return header;
}

std::vector<float> toFloat(const std::vector<double>& v) {
    return {v.begin(), v.end()};
}

void expectSameAsSlow(InMemoryVolume& volume, int factor, const ViewParams& view, ImageSize size) {
    const CoarseGrid grid = fitCoarseGrid(volume, factor, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(volume, grid);
    const Camera camera(volume.info(), view, size);
    const CoarseProjectionOptions same{.pixel = NumericalImageOptions{},
                                       .rule = CoarseRule::PixelRule};
    const std::vector<double> slow = coarseImage(grid, header, camera);
    const std::vector<double> fast = coarseProjection(grid, header, camera, same);
    double peak = 0.0;
    for (const double v : slow) peak = std::max(peak, v);
    ASSERT_GT(peak, 0.0);
    for (size_t i = 0; i < slow.size(); ++i)
        ASSERT_NEAR(fast[i], slow[i], 1e-5 * peak) << "K=" << factor << " pixel " << i;
}

TEST(CoarseProjection, EqualsTheSlowExactImageToRounding) {
    const auto volume = makeLumpyVolume(19, 14, 11);
    ViewParams oblique;
    oblique.azimuthDeg = 30;
    oblique.elevationDeg = 20;
    ViewParams perspective = oblique;
    perspective.perspective = true;
    ViewParams inside = perspective;
    inside.distance = 0.3;
    ViewParams zoomed = oblique;
    zoomed.zoom = 8;
    ViewParams axis;
    for (int k : {2, 4, 8})
        for (const ViewParams& view : {oblique, perspective, inside, zoomed, axis})
            expectSameAsSlow(*volume, k, view, {40, 32});
}

TEST(CoarseProjection, AVolumeOneVoxelThickSmallerThanAFactorOrAnisotropic) {
    const auto thin = makeLumpyVolume(9, 7, 1);
    const auto tiny = makeLumpyVolume(3, 2, 3);
    const auto stretched = makeLumpyVolume(13, 10, 9, {0.7, 1.0, 2.5});
    ViewParams view;
    view.azimuthDeg = 40;
    view.elevationDeg = 55;
    for (int k : {2, 8}) {
        expectSameAsSlow(*thin, k, view, {24, 24});
        expectSameAsSlow(*tiny, k, view, {24, 24});
        expectSameAsSlow(*stretched, k, view, {24, 24});
    }
}

TEST(CoarseProjection, WithinATenthOfAGrayOfTheReferenceOnTheEngineAt512) {
    auto source = openVolume(std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr");
    const auto volume = readAll(*source);
    const CoarseGrid grid = fitCoarseGrid(*volume, 4, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(*volume, grid);
    const ImageSize size{512, 512};
    for (bool perspective : {false, true}) {
        ViewParams view;
        view.azimuthDeg = 30;
        view.elevationDeg = 20;
        view.perspective = perspective;
        const Camera camera(volume->info(), view, size);
        // In perspective the reference's own rule through the coarse cells,
        // which equals it to rounding (above), at a sixth of its time.
        const CoarseProjectionOptions referenceRule{.pixel = NumericalImageOptions{},
                                                    .rule = CoarseRule::PixelRule};
        const std::vector<double> reference =
            perspective ? coarseProjection(grid, header, camera, referenceRule)
                        : coarseImage(grid, header, camera);
        const std::vector<double> fast = coarseProjection(grid, header, camera);
        EXPECT_LT(rmsDifferenceGray(toFloat(fast), reference, size), 0.1)
            << "perspective " << perspective;
    }
}

TEST(CoarseProjection, RefusesACloudThatIsNotResidualOrAnotherGrid) {
    const auto volume = makeLumpyVolume(8, 8, 8);
    const CoarseGrid grid = fitCoarseGrid(*volume, 2, CoarseFit::TentMean);
    const Camera camera(volume->info(), ViewParams{}, {8, 8});
    CloudHeader header = residualHeader(*volume, grid);
    CloudHeader other = header;
    other.residual->factor = 4;
    EXPECT_THROW(coarseProjection(grid, other, camera), ArgumentError);
    header.residual.reset();
    EXPECT_THROW(coarseProjection(grid, header, camera), ArgumentError);
}

}  // namespace
}  // namespace mcvr
