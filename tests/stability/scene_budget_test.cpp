// Model no more than a scene needs: how many samples and how many bits per
// position a requested image can use (what render prints, and preprocess
// --for-size stores: stability_commands_test.cpp).

#include <cmath>

#include <gtest/gtest.h>

#include "core/image/image_quantization.h"
#include "core/render/view_budget.h"
#include "core/util/error.h"
#include "tests/stability/stability_support.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

// The bits are the fewest whose step over the volume's largest extent is
// within a quarter of the pixel: one bit fewer would not be.
void expectFewestBits(const VolumeInfo& info, const Camera& camera, double pixel) {
    const int bits = positionBitsForView(info, camera);
    const glm::dvec3 e = info.extent();
    const double extent = std::max({e.x, e.y, e.z});
    EXPECT_LE(std::ldexp(extent, -bits), pixel / 4.0);
    EXPECT_GT(std::ldexp(extent, -(bits - 1)), pixel / 4.0);
}

TEST(SceneBudget, PositionBitsResolveAQuarterPixel) {
    VolumeInfo engine;
    engine.dims = {256, 256, 128};
    for (auto [size, zoom] : {std::pair{ImageSize{256, 256}, 1.0},
                              {ImageSize{512, 512}, 1.0},
                              {ImageSize{512, 512}, 8.0},
                              {ImageSize{64, 48}, 1.5}}) {
        const Camera camera = test::axisCamera(engine, size, 30, 20, zoom);
        expectFewestBits(engine, camera, camera.pixelSize());
        test::report("positions: engine at %s, zoom %g: %d bits per axis", toString(size).c_str(),
                     zoom, positionBitsForView(engine, camera));
    }
    // 512^2 at zoom 1: pixels of 443 / 512 voxels, a quarter is 0.22, over
    // 256 voxels: 1183 steps, 11 bits; zoom 8 adds 3.
    EXPECT_EQ(positionBitsForView(engine, test::axisCamera(engine, {512, 512})), 11);
    EXPECT_EQ(positionBitsForView(engine, test::axisCamera(engine, {512, 512}, 0, 0, 8)), 14);

    ViewParams view;
    view.perspective = true;
    view.distance = 2.0;
    const Camera outside(engine, view, {256, 256});
    const double nearest = (view.distance - 1.0) * outside.baseRadius();
    expectFewestBits(engine, outside, 2.0 * nearest * outside.tanHalfFov() / 256);
    view.distance = 0.5;
    EXPECT_EQ(positionBitsForView(engine, Camera(engine, view, {256, 256})), 32);
}

TEST(SceneBudget, TheViewBudgetIsEq17ForTheSamplesInTheImage) {
    const ImageSize size{256, 256};
    EXPECT_EQ(samplesForOneGrayLevelInView(size, 1.0), samplesForOneGrayLevel(size));
    // phi (W H - phi) B^2 L^2 with B L = 16.
    EXPECT_EQ(samplesForOneGrayLevelInView(size, 0.25),
              uint64_t(std::ceil(0.25 * (65536 - 0.25) * 256)));
    EXPECT_EQ(samplesForZoomedImage(size, 2.0), samplesForOneGrayLevel({512, 512}));
    EXPECT_THROW(samplesForOneGrayLevelInView(size, 0.0), ArgumentError);
    EXPECT_THROW(samplesForOneGrayLevelInView(size, 1.5), ArgumentError);
    EXPECT_THROW(samplesForZoomedImage(size, 0.5), ArgumentError);
}

}  // namespace
}  // namespace mcvr
