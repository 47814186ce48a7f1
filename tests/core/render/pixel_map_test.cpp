#include "core/render/pixel_map.h"

#include <gtest/gtest.h>

#include "render_test_util.h"

namespace mcvr {
namespace {

using test::testHeader;

void expectMatchesCamera(const CloudHeader& h, const Camera& camera) {
    const test::Positions p =
        test::randomPositions(h, 200, 7, glm::dvec3(-1.0), glm::dvec3(10.0, 20.0, 30.0));
    const PixelMap map = PixelMap::forPositions(h, h.positions, camera);
    for (uint64_t k = 0; k < p.size(); ++k) {
        glm::dvec3 q = p.voxelIndex(h, k);
        if (h.positions == PositionEncoding::UNorm16)
            q = {p.unorm16[3 * k], p.unorm16[3 * k + 1], p.unorm16[3 * k + 2]};
        const glm::dvec2 fast = map.apply(q);
        const glm::dvec2 slow = camera.project(h.volume.indexToWorld(p.voxelIndex(h, k)));
        EXPECT_NEAR(fast.x, slow.x, 1e-9);
        EXPECT_NEAR(fast.y, slow.y, 1e-9);
    }
}

TEST(PixelMap, FoldsDecodeWorldAndProjectionForBothEncodings) {
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = 20;
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32}) {
        SCOPED_TRACE(encodingName(e));
        const CloudHeader h = testHeader(e);
        expectMatchesCamera(h, Camera(h.volume, view, {64, 48}));
        view.perspective = true;
        view.distance = 1.5;
        expectMatchesCamera(h, Camera(h.volume, view, {64, 48}));
        view.perspective = false;
    }
}

TEST(PixelMap, FollowsAPannedCamera) {
    ViewParams view;
    view.azimuthDeg = -40;
    view.elevationDeg = 15;
    view.zoom = 2.5;
    view.panX = 0.3;
    view.panY = -0.45;
    const CloudHeader h = testHeader(PositionEncoding::UNorm16);
    expectMatchesCamera(h, Camera(h.volume, view, {64, 48}));
    view.perspective = true;
    expectMatchesCamera(h, Camera(h.volume, view, {64, 48}));
}

TEST(PixelMap, PerspectiveMapDropsPointsBehindTheEye) {
    const CloudHeader h = testHeader(PositionEncoding::Float32);
    ViewParams view;
    view.perspective = true;
    view.distance = 0.2;  // the eye inside the volume: half the samples are behind it
    const Camera camera(h.volume, view, {32, 32});
    const PixelMap map = PixelMap::forPositions(h, h.positions, camera);
    // Voxel-index z = 0 is far behind an eye at world z = -0.2 R0.
    EXPECT_TRUE(std::isnan(map.apply({5, 10, 0}).x));
    EXPECT_FALSE(std::isnan(map.apply({5, 10, 29}).x));
}

}  // namespace
}  // namespace mcvr
