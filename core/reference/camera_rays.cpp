#include "core/reference/camera_rays.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace mcvr {

CameraRays::CameraRays(const Camera& camera, const ReconstructedDensity& density)
    : CameraRays(camera, density.info(), density.cellShift(), density.supportLo(),
                 density.supportHi()) {}

CameraRays::CameraRays(const Camera& camera, const VolumeInfo& info, double cellShift,
                       const glm::dvec3& lo, const glm::dvec3& hi)
    : camera_(camera),
      lo_(lo),
      hi_(hi),
      cellPerWorld_(1.0 / info.spacing),
      originCell_(0.5 * info.extent() / info.spacing - 0.5 + cellShift) {
    // Camera::project scales perspective by H / (2 z tan(fov / 2)): one pixel
    // spans 2 tan(fov / 2) / H in the tangent plane.
    scale_ = camera.perspective() ? 2.0 * camera.tanHalfFov() / camera.size().height
                                  : camera.pixelSize();
    pixelMeasure_ = scale_ * scale_;
}

CellRay CameraRays::line(glm::dvec2 pixel) const {
    const double a = (pixel.x - 0.5 * camera_.size().width) * scale_;
    const double b = (0.5 * camera_.size().height - pixel.y) * scale_;
    glm::dvec3 start, direction;
    CellRay r;
    r.tMin = -INFINITY;
    r.tMax = INFINITY;
    if (camera_.perspective()) {
        start = camera_.eye();
        direction = camera_.forward() + a * camera_.right() + b * camera_.up();
        r.tMin = camera_.nearDistance();
    } else {
        start = a * camera_.right() + b * camera_.up();
        direction = camera_.forward();
    }
    r.origin = originCell_ + start * cellPerWorld_;
    r.direction = direction * cellPerWorld_;
    r.depthWeighted = camera_.perspective();
    r.worldPerT = glm::length(direction);
    return r;
}

bool CameraRays::ray(glm::dvec2 pixel, CellRay* out) const {
    CellRay r = line(pixel);
    double tMin = r.tMin, tMax = INFINITY;
    for (int axis = 0; axis < 3; ++axis) {
        const double o = r.origin[axis], d = r.direction[axis];
        if (d == 0.0) {
            if (o < lo_[axis] || o >= hi_[axis]) return false;
            continue;
        }
        double t0 = (lo_[axis] - o) / d, t1 = (hi_[axis] - o) / d;
        if (t0 > t1) std::swap(t0, t1);
        tMin = std::max(tMin, t0);
        tMax = std::min(tMax, t1);
    }
    if (!(tMax > tMin)) return false;
    r.tMin = tMin;
    r.tMax = tMax;
    *out = r;
    return true;
}

}  // namespace mcvr
