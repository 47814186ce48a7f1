#pragma once
// The view of CONVENTIONS.md: an orbit about the origin given by azimuth and
// elevation, an orthographic or perspective projection, and the mapping from
// world space to continuous pixel coordinates that every renderer shares.

#include <cstdint>
#include <string>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "core/render/view.h"
#include "core/volume/volume_info.h"

namespace mcvr {

/// Maps world points to continuous pixel coordinates for one volume, view and
/// image size. x runs over [0, W) left to right and y over [0, H) top to
/// bottom; the pixel of a point is (floor(x), floor(y)).
class Camera {
  public:
    /// Points nearer to the eye than kNearFraction * R0 are dropped in perspective.
    static constexpr double kNearFraction = 1e-6;

    /// Throws ArgumentError for an empty image, a non-positive zoom, a field of
    /// view outside (0, 180) degrees or a perspective eye distance <= 0.
    Camera(const VolumeInfo& volume, ViewParams view, ImageSize size);

    const ViewParams& view() const { return view_; }
    ImageSize size() const { return size_; }
    bool perspective() const { return view_.perspective; }

    /// Unit view direction, image right and image up in the volume's
    /// index-aligned frame, where indexToWorld places samples: the view's
    /// patient-space frame (a right-handed one, up = cross(forward, right))
    /// turned by the transpose of the volume's axes (VolumeInfo::axes).
    const glm::dvec3& forward() const { return forward_; }
    const glm::dvec3& right() const { return right_; }
    const glm::dvec3& up() const { return up_; }

    /// R0: the volume's bounding-sphere radius, the window half-size at zoom 1.
    double baseRadius() const { return baseRadius_; }
    /// R = R0 / zoom: the orthographic window is [-R, R] across the shorter side.
    double radius() const { return baseRadius_ / view_.zoom; }
    /// World size of one pixel (orthographic).
    double pixelSize() const { return pixelSize_; }
    /// tan(fov / 2) / zoom (perspective).
    double tanHalfFov() const { return tanHalfFov_; }
    /// -forward * distance * R0. The perspective centre of projection; for
    /// orthographic views only the origin of depth().
    glm::dvec3 eye() const { return -forward_ * (view_.distance * baseRadius_); }
    /// Continuous pixel coordinates of the view axis: (W/2, H/2) unless panned.
    glm::dvec2 center() const { return center_; }
    /// Distance in front of the eye below which perspective drops a point.
    double nearDistance() const { return kNearFraction * baseRadius_; }

    /// Continuous pixel coordinates of a world point. `depth`, when given,
    /// receives dot(world - eye(), forward()). In perspective a point at most
    /// nearDistance() in front of the eye has no image: the result is NaN.
    glm::dvec2 project(const glm::dvec3& world, double* depth = nullptr) const;

  private:
    ViewParams view_;
    ImageSize size_;
    double baseRadius_;
    double pixelSize_;
    double tanHalfFov_;
    glm::dvec2 center_;
    glm::dvec3 forward_, right_, up_;
};

}  // namespace mcvr
