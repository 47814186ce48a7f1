// The fast coarse projection against the slow exact one (the numerical
// reference through the fine reconstruction of g): to rounding with the same
// pixel rule on small volumes, every factor, orthographic and perspective, a
// camera inside the volume and zoom 8. Its default (the lattice) within 0.1
// gray RMS of the exact image at 512^2 on the engine, the foot and the CT
// head at K = 2, 4, 8, orthographic and perspective, zoomed, from inside
// and off axis; and back to a ray a pixel where a lattice would fail.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/image/image_metrics.h"
#include "core/render/coarse_projection.h"
#include "core/render/residual_film.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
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

std::unique_ptr<InMemoryVolume> readVolume(const std::filesystem::path& file) {
    auto source = openVolume(file);
    return readAll(*source);
}

std::unique_ptr<InMemoryVolume> engine() {
    return readVolume(std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr");
}

ViewParams obliqueView(bool perspective) {
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = 20;
    view.perspective = perspective;
    return view;
}

/// The exact rule: the reference's 20 rays a pixel through the coarse cells,
/// which equals the reference integrator to rounding (above).
const CoarseProjectionOptions kReferenceRule{.pixel = NumericalImageOptions{},
                                             .rule = CoarseRule::PixelRule};
/// The same rule on a 2 x 2 grid, extrapolated from its centre ray: a
/// quarter of the rays, within a few thousandths of a gray of the 20 on the
/// engine (checked below), so that the many views cost the tests little.
const CoarseProjectionOptions kQuickReferenceRule{
    .pixel = NumericalImageOptions{.subpixels = 2, .extrapolate = true},
    .rule = CoarseRule::PixelRule};

/// RMS and largest difference in gray levels between `image` and `reference`.
struct GrayError {
    double rms = 0.0, max = 0.0;
};

GrayError grayError(const std::vector<double>& image, const std::vector<double>& reference,
                    ImageSize size) {
    GrayError e{rmsDifferenceGray(toFloat(image), reference, size), 0.0};
    const double gray = grayScale(size);
    for (size_t i = 0; i < image.size(); ++i)
        e.max = std::max(e.max, std::abs(image[i] - reference[i]) * gray);
    return e;
}

/// The default (lattice) projection at 512^2 within 0.1 gray RMS of the
/// exact one, and no pixel more than 2 gray levels off (the lattice's worst
/// pixels sit on the sharpest kinks of h; measured at most 1 gray).
void expectWithinATenthOfAGray(InMemoryVolume& volume, int factor, const ViewParams& view) {
    const CoarseGrid grid = fitCoarseGrid(volume, factor, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(volume, grid);
    const Camera camera(volume.info(), view, {512, 512});
    const std::vector<double> reference =
        coarseProjection(grid, header, camera, kQuickReferenceRule);
    const GrayError e = grayError(coarseProjection(grid, header, camera), reference, camera.size());
    const int step = coarseLatticeStep(camera, volume.info(), factor);
    EXPECT_LT(e.rms, 0.1) << volume.info().name << " K=" << factor << " step " << step;
    EXPECT_LT(e.max, 2.0) << volume.info().name << " K=" << factor << " step " << step;
}

TEST(CoarseProjection, WithinATenthOfAGrayOfTheReferenceOnTheEngineAt512) {
    const auto volume = engine();
    const CoarseGrid grid = fitCoarseGrid(*volume, 4, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(*volume, grid);
    const Camera camera(volume->info(), obliqueView(false), {512, 512});
    ASSERT_EQ(coarseLatticeStep(camera, volume->info(), 4), 3);
    const std::vector<double> reference = coarseImage(grid, header, camera);
    const GrayError e = grayError(coarseProjection(grid, header, camera), reference, camera.size());
    EXPECT_LT(e.rms, 0.1);
    EXPECT_LT(e.max, 2.0);
}

TEST(CoarseProjection, TheQuickReferenceIsWithinAHundredthOfAGrayOfTheReference) {
    const auto volume = engine();
    const CoarseGrid grid = fitCoarseGrid(*volume, 4, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(*volume, grid);
    for (bool perspective : {false, true}) {
        const Camera camera(volume->info(), obliqueView(perspective), {512, 512});
        const GrayError e =
            grayError(coarseProjection(grid, header, camera, kQuickReferenceRule),
                      coarseProjection(grid, header, camera, kReferenceRule), camera.size());
        EXPECT_LT(e.rms, 0.01) << (perspective ? "perspective" : "orthographic");
    }
}

TEST(CoarseProjection, WithinATenthOfAGrayOnTheEngineForEveryFactorAndProjection) {
    const auto volume = engine();
    for (int k : {2, 4, 8})
        for (bool perspective : {false, true})
            expectWithinATenthOfAGray(*volume, k, obliqueView(perspective));
}

TEST(CoarseProjection, WithinATenthOfAGrayZoomedInsideAndOffAxis) {
    const auto volume = engine();
    ViewParams zoom2 = obliqueView(false), zoom8 = zoom2;
    zoom2.zoom = 2;
    zoom8.zoom = 8;
    ViewParams inside = obliqueView(true);
    inside.distance = 0.3;
    inside.fovDeg = 90;
    ViewParams offAxis = obliqueView(true);
    offAxis.distance = 2;
    offAxis.fovDeg = 20;
    offAxis.panX = 0.3;
    for (const ViewParams& view : {zoom2, zoom8, inside, offAxis})
        expectWithinATenthOfAGray(*volume, 4, view);
}

void expectWithinATenthOnSharedVolume(const char* name) {
    const auto file = std::filesystem::path(MCVR_SHARED_DATA) / name;
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
    const auto volume = readVolume(file);
    for (int k : {2, 4, 8})
        for (bool perspective : {false, true})
            expectWithinATenthOfAGray(*volume, k, obliqueView(perspective));
}

TEST(CoarseProjection, WithinATenthOfAGrayOnTheFoot) {
    expectWithinATenthOnSharedVolume("foot.nhdr");
}

TEST(CoarseProjection, WithinATenthOfAGrayOnTheCtHead) {
    expectWithinATenthOnSharedVolume("cthead.nhdr");
}

// Where the view axis runs along a cell face the kinks of h project to
// straight lines that a lattice smears (0.3 gray at step 2 on the engine's
// axis view): the default falls back to a ray through every pixel.
TEST(CoarseProjection, FallsBackToARayAPixelWhereTheViewRunsAlongAFace) {
    const auto volume = engine();
    const CoarseGrid grid = fitCoarseGrid(*volume, 4, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(*volume, grid);
    ViewParams axis, grazing = obliqueView(false);
    grazing.elevationDeg = 5;
    for (const ViewParams& view : {axis, grazing}) {
        const Camera camera(volume->info(), view, {512, 512});
        EXPECT_EQ(coarseLatticeStep(camera, volume->info(), 4), 1);
    }
    const Camera camera(volume->info(), axis, {512, 512});
    const std::vector<double> reference = coarseProjection(grid, header, camera, kReferenceRule);
    const std::vector<double> fallback = coarseProjection(grid, header, camera);
    EXPECT_EQ(fallback, coarseProjection(grid, header, camera,
                                         {.rule = CoarseRule::PixelRule, .latticeStep = 0}));
    EXPECT_LT(grayError(fallback, reference, camera.size()).rms, 0.1);
    const CoarseProjectionOptions forced{.latticeStep = 2};
    EXPECT_GT(
        grayError(coarseProjection(grid, header, camera, forced), reference, camera.size()).rms,
        0.2);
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
