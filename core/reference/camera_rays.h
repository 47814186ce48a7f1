#pragma once
// The rays behind a camera's pixels, in the cell coordinates of a
// ReconstructedDensity, parametrized so that a pixel's value is a plain
// double integral: over the pixel's square in continuous pixel coordinates,
// and along each ray of f times a weight. Orthographic rays run along the
// view direction (weight 1); perspective rays are parametrized by depth z
// in front of the eye, and the pyramid's volume element is z^2 dz da db.

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "core/reference/reconstructed_density.h"
#include "core/render/camera.h"

namespace mcvr {

/// c(t) = origin + t * direction in cell coordinates for t in [tMin, tMax],
/// already clipped to the density's support (and, in perspective, to the
/// near distance). The integrand is f(c(t)) * t^2 when depthWeighted.
struct CellRay {
    glm::dvec3 origin{0.0}, direction{0.0};
    double tMin = 0.0, tMax = 0.0;
    bool depthWeighted = false;
    /// World length per unit of t (1 for orthographic rays).
    double worldPerT = 1.0;
};

/// Generates the clipped ray through any point of the image.
class CameraRays {
  public:
    CameraRays(const Camera& camera, const ReconstructedDensity& density);
    /// The same for a density of `info`'s geometry whose cell coordinates are
    /// voxel indices plus `cellShift` and whose support is [lo, hi).
    CameraRays(const Camera& camera, const VolumeInfo& info, double cellShift, const glm::dvec3& lo,
               const glm::dvec3& hi);

    /// The ray through continuous pixel coordinates `pixel` (x right, y down,
    /// pixel (u, v) covering [u, u+1) x [v, v+1)); false when it misses the support.
    bool ray(glm::dvec2 pixel, CellRay* out) const;
    /// The same ray unclipped: tMin and tMax infinite (in perspective, tMin
    /// the near distance).
    CellRay line(glm::dvec2 pixel) const;

    /// The world measure per unit area of pixel coordinates: the pixel's area
    /// in the view plane (orthographic), or in the tangent plane at unit depth
    /// (perspective). Times the ray integrals averaged over a pixel, it gives
    /// the integral of f over the pixel's prism or pyramid.
    double pixelMeasure() const { return pixelMeasure_; }

  private:
    Camera camera_;
    glm::dvec3 lo_, hi_;
    glm::dvec3 cellPerWorld_;
    glm::dvec3 originCell_;  // cell coordinates of the world origin
    double scale_;           // world (or tangent) units per pixel
    double pixelMeasure_;
};

}  // namespace mcvr
