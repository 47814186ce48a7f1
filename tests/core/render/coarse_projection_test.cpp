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
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "core/image/image_metrics.h"
#include "core/render/coarse_projection.h"
#include "core/render/face_projection.h"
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
// axis view): orthographic views there take faceProjection, perspective ones
// a ray through every pixel.
TEST(CoarseProjection, ViewsAlongAFaceTakeTheFaceRuleOrARayAPixel) {
    const auto volume = engine();
    const CoarseGrid grid = fitCoarseGrid(*volume, 4, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(*volume, grid);
    ViewParams axis, grazing = obliqueView(true);
    grazing.elevationDeg = 0;
    ViewParams inside = grazing;
    inside.distance = 0.3;
    inside.fovDeg = 90;
    for (const ViewParams& view : {axis, grazing, inside}) {
        const Camera camera(volume->info(), view, {512, 512});
        EXPECT_EQ(coarseLatticeStep(camera, volume->info(), 4), 1);
    }
    for (const ViewParams& view : {grazing, inside}) {
        const Camera camera(volume->info(), view, {512, 512});
        EXPECT_FALSE(faceAlignment(camera));
        const std::vector<double> exact =
            coarseProjection(grid, header, camera, kQuickReferenceRule);
        const GrayError midpoint =
            grayError(coarseProjection(grid, header, camera, {.rule = CoarseRule::PixelRule}),
                      exact, camera.size());
        const GrayError e = grayError(coarseProjection(grid, header, camera), exact, camera.size());
        EXPECT_LT(e.rms, 0.6 * midpoint.rms);
        EXPECT_LT(e.max, midpoint.max);
    }
    const Camera camera(volume->info(), axis, {512, 512});
    const std::vector<double> reference = coarseProjection(grid, header, camera, kReferenceRule);
    EXPECT_LT(grayError(coarseProjection(grid, header, camera), reference, camera.size()).rms, 0.1);
    const CoarseProjectionOptions forced{.latticeStep = 2};
    EXPECT_GT(
        grayError(coarseProjection(grid, header, camera, forced), reference, camera.size()).rms,
        0.2);
}

// Small images of small volumes, where a coarse cell projects to about a
// pixel (lattice step 1): one ray through each pixel's centre misses the
// pixel mean by about a third of a gray level RMS on the engine at 128^2 and
// on a 20 x 16 x 12 phantom of sharp shells at 24^2. With the midpoint
// rule's leading error added back (a 24th of the image's Laplacian), or 2 x
// 2 rays where a cell is smaller than a pixel, each case is within a tenth.
TEST(CoarseProjection, WithinATenthOfAGrayWhereACellIsAboutAPixel) {
    const auto shells = test::makeVolume(20, 16, 12,
                                         [](int64_t i, int64_t j, int64_t k) {
                                             const double r = std::hypot(
                                                 (i - 9.5) / 8.0, (j - 7.0) / 6.0, (k - 6.0) / 5.0);
                                             return float(r < 0.6 ? 200 : r < 1.0 ? 60 : 0);
                                         },
                                         {1.0, 1.2, 0.9});
    const auto volume = engine();
    struct Case {
        InMemoryVolume* volume;
        int factor;
        ImageSize size;
        bool perspective;
    };
    for (const Case& c :
         {Case{shells.get(), 2, {24, 24}, false}, Case{shells.get(), 4, {32, 32}, false},
          Case{volume.get(), 2, {128, 128}, false}, Case{volume.get(), 2, {256, 256}, false},
          Case{volume.get(), 4, {128, 128}, true}}) {
        const CoarseGrid grid = fitCoarseGrid(*c.volume, c.factor, CoarseFit::TentMean);
        const CloudHeader header = residualHeader(*c.volume, grid);
        const Camera camera(c.volume->info(), obliqueView(c.perspective), c.size);
        SCOPED_TRACE(std::to_string(c.size.width) + "^2 K=" + std::to_string(c.factor));
        ASSERT_EQ(coarseLatticeStep(camera, c.volume->info(), c.factor), 1);
        const std::vector<double> exact = coarseProjection(grid, header, camera, kReferenceRule);
        const double rms = grayError(coarseProjection(grid, header, camera), exact, c.size).rms;
        const double midpoint =
            grayError(coarseProjection(grid, header, camera, {.rule = CoarseRule::PixelRule}),
                      exact, c.size)
                .rms;
        std::printf("[coarse] %dx%d K=%d %s: %.3f gray RMS (a bare ray a pixel: %.3f)\n",
                    c.size.width, c.size.height, c.factor,
                    c.perspective ? "perspective" : "orthographic", rms, midpoint);
        EXPECT_LT(rms, 0.1);
    }
}

ViewParams orthographicView(double azimuth, double elevation, double zoom = 1.0) {
    ViewParams view;
    view.azimuthDeg = azimuth;
    view.elevationDeg = elevation;
    view.zoom = zoom;
    return view;
}

TEST(FaceProjection, FindsTheGridAxisAnImageAxisRunsAlong) {
    const auto volume = makeLumpyVolume(19, 14, 11, {0.7, 1.0, 2.5});
    const auto alignment = [&](const ViewParams& view) {
        return faceAlignment(Camera(volume->info(), view, {40, 32}));
    };
    const auto expect = [&](const ViewParams& view, int axis, bool rows) {
        const std::optional<FaceAlignment> a = alignment(view);
        ASSERT_TRUE(a) << "az " << view.azimuthDeg << " el " << view.elevationDeg;
        EXPECT_EQ(a->axis, axis);
        EXPECT_EQ(a->rows, rows);
    };
    expect(orthographicView(30, 0), 1, true);
    expect(orthographicView(0, 0), 1, true);
    expect(orthographicView(0, 20), 0, false);
    expect(orthographicView(90, -35), 2, false);
    expect(orthographicView(0, 90), 2, true);
    EXPECT_FALSE(alignment(orthographicView(30, 20)));
    EXPECT_FALSE(alignment(orthographicView(30, 90)));
    ViewParams perspective = orthographicView(30, 0);
    perspective.perspective = true;
    EXPECT_FALSE(alignment(perspective));
}

/// The face rule with many rays across a strip against the pixel rule with
/// as many a side, unextrapolated: both tend to the exact image, the face
/// rule exact along A already; they agree to the midpoint rule's error.
void expectFaceRuleConverges(InMemoryVolume& volume, int factor, const ViewParams& view) {
    const CoarseGrid grid = fitCoarseGrid(volume, factor, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(volume, grid);
    const Camera camera(volume.info(), view, {40, 32});
    ASSERT_TRUE(faceAlignment(camera));
    constexpr int kRays = 48;
    const std::vector<double> face = coarseProjection(grid, header, camera, {.faceSubrays = kRays});
    const std::vector<double> exact = coarseProjection(
        grid, header, camera,
        {.pixel = {.subpixels = kRays, .extrapolate = false}, .rule = CoarseRule::PixelRule});
    const double peak = *std::max_element(exact.begin(), exact.end());
    ASSERT_GT(peak, 0.0);
    for (size_t i = 0; i < exact.size(); ++i)
        ASSERT_NEAR(face[i], exact[i], 2e-4 * peak)
            << volume.info().name << " K=" << factor << " az " << view.azimuthDeg << " el "
            << view.elevationDeg << " pixel " << i;
}

TEST(FaceProjection, TendsToTheExactImageOnSmallVolumes) {
    const auto lumpy = makeLumpyVolume(19, 14, 11);
    const auto stretched = makeLumpyVolume(13, 10, 9, {0.7, 1.0, 2.5});
    const auto tiny = makeLumpyVolume(3, 2, 3);
    for (int k : {2, 4, 8})
        for (InMemoryVolume* v : {lumpy.get(), stretched.get(), tiny.get()})
            for (const ViewParams& view :
                 {orthographicView(30, 0), orthographicView(0, 0), orthographicView(90, 0),
                  orthographicView(0, 90), orthographicView(0, 25), orthographicView(30, 0, 3)})
                expectFaceRuleConverges(*v, k, view);
}

/// The default projection of a face-aligned view against `rule`: within
/// `rms` gray levels RMS, no pixel more than `max` off.
void expectFaceRuleNear(InMemoryVolume& volume, int factor, const ViewParams& view, ImageSize size,
                        const CoarseProjectionOptions& rule, double rms, double max) {
    const CoarseGrid grid = fitCoarseGrid(volume, factor, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(volume, grid);
    const Camera camera(volume.info(), view, size);
    ASSERT_TRUE(faceAlignment(camera));
    const std::vector<double> reference = coarseProjection(grid, header, camera, rule);
    const GrayError e = grayError(coarseProjection(grid, header, camera), reference, size);
    const std::string what = volume.info().name + " K=" + std::to_string(factor) + " az " +
                             std::to_string(view.azimuthDeg) + " el " +
                             std::to_string(view.elevationDeg) + " zoom " +
                             std::to_string(view.zoom) + " " + toString(size);
    EXPECT_LT(e.rms, rms) << what;
    EXPECT_LT(e.max, max) << what;
}

// The pixel rule unextrapolated with N x N rays a pixel: at elevation 0
// the kinks of h at its y nodes run along the pixel rows, where
// extrapolation does not apply (numerical_image.h) and the midpoint rule's
// error falls as 1/N^2 (on the foot at 256^2, 4 x 4 rays are 0.07 gray RMS
// and 2.8 at the worst pixel off the face rule, 16 x 16 rays 0.002 and
// 0.05), while the face rule is exact along y. The bounds below are the
// reference's own error at 8 x 8 rays (256^2) and 4 x 4 (512^2) with room.
CoarseProjectionOptions unextrapolated(int n) {
    return {.pixel = {.subpixels = n, .extrapolate = false}, .rule = CoarseRule::PixelRule};
}

void expectFaceRuleAt256(InMemoryVolume& volume, int factor, const ViewParams& view) {
    expectFaceRuleNear(volume, factor, view, {256, 256}, unextrapolated(8), 0.05, 1.0);
}

void expectFaceRuleAt512(InMemoryVolume& volume, int factor, const ViewParams& view) {
    expectFaceRuleNear(volume, factor, view, {512, 512}, unextrapolated(4), 0.1, 2.0);
}

TEST(FaceProjection, WithinATenthOfAGrayOnTheEngineAt256And512) {
    const auto volume = engine();
    for (const ViewParams& view : {orthographicView(30, 0), orthographicView(1, 0),
                                   orthographicView(0, 25), orthographicView(61, 0, 8)})
        expectFaceRuleAt256(*volume, 2, view);
    expectFaceRuleAt256(*volume, 8, orthographicView(30, 0));
    for (const ViewParams& view : {orthographicView(30, 0), orthographicView(30, 0, 2)})
        expectFaceRuleAt512(*volume, 4, view);
}

// Along an axis the face rule is exact (both directions across the rays by
// node weights); the pixel rule's error falls as 1/N^2 (on the engine at
// 256^2, 16 x 16 rays a pixel are within 0.003 gray RMS of the face rule,
// 4 x 4 rays 0.04 with 1.4 at the worst pixel, and one ray a pixel, which
// these views took before, 0.7 and 23).
TEST(FaceProjection, ExactOnViewsAlongAnAxis) {
    const auto volume = engine();
    for (const ViewParams& view :
         {orthographicView(0, 0), orthographicView(90, 0), orthographicView(0, 90)})
        expectFaceRuleAt256(*volume, 2, view);
    expectFaceRuleAt256(*volume, 8, orthographicView(0, 90));
}

TEST(FaceProjection, WithinATenthOfAGrayOnTheFootAndTheCtHead) {
    int found = 0;
    for (const char* name : {"foot.nhdr", "cthead.nhdr"}) {
        const auto file = std::filesystem::path(MCVR_SHARED_DATA) / name;
        if (!std::filesystem::exists(file)) continue;
        ++found;
        const auto volume = readVolume(file);
        expectFaceRuleAt256(*volume, 2, orthographicView(30, 0));
        for (const ViewParams& view : {orthographicView(30, 0), orthographicView(0, 90)})
            expectFaceRuleAt512(*volume, 4, view);
    }
    if (found == 0) GTEST_SKIP() << "neither volume is in " << MCVR_SHARED_DATA;
}

/// The thin clients' view against the reference integrator itself (the
/// fine reconstruction of g).
TEST(FaceProjection, WithinATenthOfAGrayOfTheReferenceIntegratorAt256) {
    const auto volume = engine();
    const CoarseGrid grid = fitCoarseGrid(*volume, 2, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(*volume, grid);
    const Camera camera(volume->info(), orthographicView(30, 0), {256, 256});
    const GrayError e = grayError(coarseProjection(grid, header, camera),
                                  coarseImage(grid, header, camera), camera.size());
    EXPECT_LT(e.rms, 0.1);
    EXPECT_LT(e.max, 1.0);
}

TEST(FaceProjection, AFieldServesManyViewsAsTheGridDoes) {
    const auto volume = makeLumpyVolume(19, 14, 11);
    const CoarseGrid grid = fitCoarseGrid(*volume, 2, CoarseFit::TentMean);
    const CloudHeader header = residualHeader(*volume, grid);
    const CoarseField field(grid);
    for (const ViewParams& view :
         {orthographicView(30, 0), orthographicView(0, 25), orthographicView(0, 90),
          obliqueView(false), obliqueView(true)}) {
        const Camera camera(volume->info(), view, {40, 32});
        EXPECT_EQ(coarseProjection(field, header, camera), coarseProjection(grid, header, camera));
    }
    CloudHeader other = header;
    other.residual->factor = 4;
    const Camera camera(volume->info(), ViewParams{}, {8, 8});
    EXPECT_THROW(coarseProjection(field, other, camera), ArgumentError);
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
