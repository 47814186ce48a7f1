#include "core/reference/reference_image.h"

#include <cmath>

#include "core/reference/axis_projection.h"

namespace mcvr {

namespace {

/// The tolerance exactAxisImage allows.
bool alongAxis(const glm::dvec3& v) {
    constexpr double kTolerance = 1e-9;
    int small = 0;
    for (int a = 0; a < 3; ++a) small += std::abs(v[a]) < kTolerance;
    return small == 2;
}

}  // namespace

bool closedFormApplies(const Camera& camera) {
    return !camera.perspective() && alongAxis(camera.forward()) && alongAxis(camera.right()) &&
           alongAxis(camera.up());
}

ReferenceImage referenceImage(const InMemoryVolume& volume, KernelType kernel, const Camera& camera,
                              const NumericalImageOptions& options) {
    if (closedFormApplies(camera)) return {exactAxisImage(volume, kernel, camera), true};
    return {numericalImage(volume, kernel, camera, options), false};
}

}  // namespace mcvr
