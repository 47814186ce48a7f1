#include "core/render/camera.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/util/error.h"

namespace mcvr {
namespace {

VolumeInfo cube(double edge = 2.0) {
    VolumeInfo v;
    v.dims = {10, 10, 10};
    v.spacing = glm::dvec3(edge / 10.0);
    v.name = "cube";
    return v;
}

Camera orbit(double az, double el, ImageSize size = {100, 100}) {
    ViewParams view;
    view.azimuthDeg = az;
    view.elevationDeg = el;
    return Camera(cube(), view, size);
}

void expectVec(const glm::dvec3& actual, const glm::dvec3& expected) {
    EXPECT_NEAR(actual.x, expected.x, 1e-15) << "x";
    EXPECT_NEAR(actual.y, expected.y, 1e-15) << "y";
    EXPECT_NEAR(actual.z, expected.z, 1e-15) << "z";
}

TEST(Camera, AxisViewsFollowTheConventions) {
    struct Case {
        double az, el;
        glm::dvec3 f, r, u;
    };
    const Case cases[] = {
        {0, 0, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}},     {90, 0, {1, 0, 0}, {0, 0, -1}, {0, 1, 0}},
        {180, 0, {0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}, {270, 0, {-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
        {-90, 0, {-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},  {0, 90, {0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
        {0, -90, {0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(testing::Message() << "az " << c.az << " el " << c.el);
        const Camera cam = orbit(c.az, c.el);
        // Multiples of 90 degrees are exact, not merely close.
        EXPECT_EQ(cam.forward(), c.f);
        EXPECT_EQ(cam.right(), c.r);
        EXPECT_EQ(cam.up(), c.u);
    }
}

TEST(Camera, GeneralViewIsARightHandedOrthonormalFrame) {
    const Camera cam = orbit(30, 20);
    const double az = std::numbers::pi / 6, el = std::numbers::pi / 9;
    expectVec(cam.forward(),
              {std::sin(az) * std::cos(el), -std::sin(el), std::cos(az) * std::cos(el)});
    expectVec(cam.right(), {std::cos(az), 0.0, -std::sin(az)});
    EXPECT_NEAR(glm::dot(cam.forward(), cam.right()), 0.0, 1e-15);
    EXPECT_NEAR(glm::dot(cam.up(), cam.right()), 0.0, 1e-15);
    EXPECT_NEAR(glm::length(cam.up()), 1.0, 1e-15);
    expectVec(glm::cross(cam.right(), cam.up()), cam.forward());
    // Raising the elevation lifts the camera: it then looks down (forward.y < 0).
    EXPECT_LT(cam.forward().y, 0.0);
}

TEST(Camera, EyeSitsBehindTheOriginAtTheGivenDistance) {
    const Camera cam = orbit(0, 0);
    const double r0 = cube().boundingRadius();
    EXPECT_DOUBLE_EQ(cam.baseRadius(), r0);
    expectVec(cam.eye(), {0, 0, -3 * r0});
    const Camera side = orbit(90, 0);
    expectVec(side.eye(), {-3 * r0, 0, 0});
    double depth = 0;
    side.project({0, 0, 0}, &depth);
    EXPECT_DOUBLE_EQ(depth, 3 * r0);
}

TEST(Camera, OrthographicProjectionOfKnownPoints) {
    const Camera cam = orbit(0, 0);  // 100 x 100 over [-R, R]: p = R / 50
    const double r = cam.radius();
    EXPECT_DOUBLE_EQ(cam.pixelSize(), r / 50);
    const glm::dvec2 centre = cam.project({0, 0, 0});
    EXPECT_DOUBLE_EQ(centre.x, 50);
    EXPECT_DOUBLE_EQ(centre.y, 50);
    const glm::dvec2 right = cam.project({r / 2, 0, 0});
    EXPECT_DOUBLE_EQ(right.x, 75);
    EXPECT_DOUBLE_EQ(right.y, 50);
    const glm::dvec2 up = cam.project({0, r / 2, 0});
    EXPECT_DOUBLE_EQ(up.x, 50);
    EXPECT_DOUBLE_EQ(up.y, 25);
    // Depth along the view does not move a point in an orthographic image.
    const glm::dvec2 deep = cam.project({r / 2, r / 2, 0.7 * r});
    EXPECT_DOUBLE_EQ(deep.x, 75);
    EXPECT_DOUBLE_EQ(deep.y, 25);
    // The window's corners are the image's corners.
    const glm::dvec2 topLeft = cam.project({-r, r, 0});
    EXPECT_NEAR(topLeft.x, 0, 1e-12);
    EXPECT_NEAR(topLeft.y, 0, 1e-12);
}

TEST(Camera, AtAzimuth90WorldMinusZIsImageRight) {
    const Camera cam = orbit(90, 0);
    const double r = cam.radius();
    EXPECT_DOUBLE_EQ(cam.project({0, 0, -r / 2}).x, 75);
    EXPECT_DOUBLE_EQ(cam.project({0, 0, r / 2}).x, 25);
    EXPECT_DOUBLE_EQ(orbit(180, 0).project({-r / 2, 0, 0}).x, 75);
    // Looking down (elevation 90) image up is world +z.
    EXPECT_DOUBLE_EQ(orbit(0, 90).project({0, 0, r / 2}).y, 25);
}

TEST(Camera, NonSquareImagesKeepSquarePixelsAndFitTheShorterSide) {
    const Camera wide = orbit(0, 0, {200, 100});
    const double r = wide.radius();
    EXPECT_DOUBLE_EQ(wide.pixelSize(), r / 50);
    EXPECT_DOUBLE_EQ(wide.project({r, 0, 0}).x, 150);
    EXPECT_NEAR(wide.project({0, r, 0}).y, 0, 1e-12);
    EXPECT_DOUBLE_EQ(wide.project({0, 0, 0}).x, 100);

    const Camera tall = orbit(0, 0, {100, 200});
    EXPECT_DOUBLE_EQ(tall.pixelSize(), r / 50);
    EXPECT_NEAR(tall.project({r, 0, 0}).x, 100, 1e-12);
    EXPECT_DOUBLE_EQ(tall.project({0, r, 0}).y, 50);
}

TEST(Camera, ZoomShrinksTheWindow) {
    ViewParams view;
    view.zoom = 2;
    const Camera cam(cube(), view, {100, 100});
    const double r0 = cube().boundingRadius();
    EXPECT_DOUBLE_EQ(cam.radius(), r0 / 2);
    EXPECT_NEAR(cam.project({r0 / 2, 0, 0}).x, 100, 1e-12);
    EXPECT_NEAR(cam.project({r0 / 4, 0, 0}).x, 75, 1e-12);
}

TEST(Camera, PerspectiveCentreAndKnownAngles) {
    ViewParams view;
    view.perspective = true;
    view.fovDeg = 40;
    const Camera cam(cube(), view, {120, 100});
    const glm::dvec2 centre = cam.project({0, 0, 0});
    EXPECT_DOUBLE_EQ(centre.x, 60);
    EXPECT_DOUBLE_EQ(centre.y, 50);

    // A point seen at half the vertical FOV above the axis lies on the top
    // edge; the same angle to the right is H/2 pixels right (square pixels).
    const double half = 20 * std::numbers::pi / 180;
    const glm::dvec3 eye = cam.eye();
    const double z = 2.0;
    const glm::dvec2 top = cam.project(eye + z * cam.forward() + z * std::tan(half) * cam.up());
    EXPECT_NEAR(top.x, 60, 1e-9);
    EXPECT_NEAR(top.y, 0, 1e-9);
    const glm::dvec2 right =
        cam.project(eye + z * cam.forward() + z * std::tan(half) * cam.right());
    EXPECT_NEAR(right.x, 110, 1e-9);
    EXPECT_NEAR(right.y, 50, 1e-9);
    // Farther points at the same angle land on the same pixel coordinate.
    const glm::dvec2 far =
        cam.project(eye + 3 * z * cam.forward() + 3 * z * std::tan(half) * cam.right());
    EXPECT_NEAR(far.x, 110, 1e-9);
}

TEST(Camera, PerspectiveZoomNarrowsTheView) {
    ViewParams view;
    view.perspective = true;
    view.fovDeg = 60;
    view.zoom = 2;
    const Camera cam(cube(), view, {100, 100});
    const double t = std::tan(std::numbers::pi / 6) / 2;
    EXPECT_NEAR(cam.tanHalfFov(), t, 1e-15);
    const glm::dvec2 edge = cam.project(cam.eye() + cam.forward() + t * cam.right());
    EXPECT_NEAR(edge.x, 100, 1e-9);
}

TEST(Camera, PerspectiveDropsPointsBehindOrAtTheEye) {
    ViewParams view;
    view.perspective = true;
    const Camera cam(cube(), view, {64, 64});
    double depth = 0;
    const glm::dvec2 behind = cam.project(cam.eye() - cam.forward(), &depth);
    EXPECT_TRUE(std::isnan(behind.x) && std::isnan(behind.y));
    EXPECT_DOUBLE_EQ(depth, -1.0);
    EXPECT_TRUE(std::isnan(cam.project(cam.eye()).x));
    EXPECT_TRUE(std::isnan(cam.project(cam.eye() + 0.5 * cam.nearDistance() * cam.forward()).x));
    EXPECT_FALSE(std::isnan(cam.project(cam.eye() + 0.1 * cam.forward()).x));
}

TEST(Camera, RejectsBadParameters) {
    auto make = [](ViewParams v, ImageSize s = {8, 8}) { return Camera(cube(), v, s); };
    ViewParams v;
    EXPECT_THROW(make(v, {0, 8}), ArgumentError);
    EXPECT_THROW(make(v, {8, kMaxImageSide + 1}), ArgumentError);
    v.zoom = 0;
    EXPECT_THROW(make(v), ArgumentError);
    v = {};
    v.azimuthDeg = std::nan("");
    EXPECT_THROW(make(v), ArgumentError);
    v = {};
    v.perspective = true;
    v.fovDeg = 180;
    EXPECT_THROW(make(v), ArgumentError);
    v.fovDeg = 30;
    v.distance = 0;
    EXPECT_THROW(make(v), ArgumentError);
    VolumeInfo empty;
    EXPECT_THROW(Camera(empty, ViewParams{}, {8, 8}), ArgumentError);
}

TEST(ImageSize, ParsesWidthByHeight) {
    EXPECT_EQ(parseImageSize("512x512"), (ImageSize{512, 512}));
    EXPECT_EQ(parseImageSize("640X480"), (ImageSize{640, 480}));
    EXPECT_EQ(parseImageSize("1x1"), (ImageSize{1, 1}));
    EXPECT_EQ(toString(ImageSize{640, 480}), "640x480");
    for (const char* bad : {"", "512", "x512", "512x", "0x5", "-1x5", "5x5x5", " 512x512",
                            "512x512 ", "20000x10", "12ax4", "4x99999999999"}) {
        SCOPED_TRACE(bad);
        EXPECT_THROW(parseImageSize(bad), ArgumentError);
    }
    try {
        parseImageSize("12by4");
        FAIL() << "no exception";
    } catch (const ArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("12by4"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("WIDTHxHEIGHT"), std::string::npos);
    }
}

TEST(Camera, PanMovesTheWindowAcrossTheViewPlane) {
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = -20;
    view.zoom = 4.0;
    const ImageSize size{80, 60};
    const Camera still(cube(), view, size);
    view.panX = 0.25;
    view.panY = -0.5;
    const Camera panned(cube(), view, size);
    const double r0 = still.baseRadius();
    // Orthographic: the point (panX, panY) R0 in the view plane is the new
    // centre, and every point moves by the same whole shift.
    const glm::dvec3 target = (0.25 * still.right() - 0.5 * still.up()) * r0;
    const glm::dvec2 c = panned.project(target);
    EXPECT_NEAR(c.x, 40.0, 1e-12);
    EXPECT_NEAR(c.y, 30.0, 1e-12);
    const glm::dvec2 shift = {-0.25 * r0 / still.pixelSize(), -0.5 * r0 / still.pixelSize()};
    for (const glm::dvec3 p : {glm::dvec3(0.3, -0.2, 0.7), glm::dvec3(-0.9, 0.4, 0.1)}) {
        const glm::dvec2 a = still.project(p), b = panned.project(p);
        EXPECT_NEAR(b.x - a.x, shift.x, 1e-12);
        EXPECT_NEAR(b.y - a.y, shift.y, 1e-12);
    }
    // Perspective: the ray at (panX, panY) tan(fov / 2) on the plane one
    // unit in front of the eye goes through the image centre.
    view.perspective = true;
    view.fovDeg = 40.0;
    view.zoom = 1.0;
    const Camera eye(cube(), view, size);
    const double t = std::tan(20.0 * std::numbers::pi / 180.0);
    const glm::dvec3 onRay =
        eye.eye() + 2.0 * (eye.forward() + t * (0.25 * eye.right() - 0.5 * eye.up()));
    const glm::dvec2 e = eye.project(onRay);
    EXPECT_NEAR(e.x, 40.0, 1e-9);
    EXPECT_NEAR(e.y, 30.0, 1e-9);
    view.panX = std::nan("");
    EXPECT_THROW(Camera(cube(), view, size), ArgumentError);
}

}  // namespace
}  // namespace mcvr
