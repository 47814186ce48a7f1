#include "core/reference/siddon_projector.h"

#include "core/reference/camera_rays.h"
#include "core/reference/pixel_loop.h"
#include "core/reference/ray_integral.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

BaselineImage siddonImage(const ReconstructedDensity& density, const Camera& camera) {
    if (density.kernel() != KernelType::Box)
        throw ArgumentError("Siddon's traversal integrates the box (nearest) reconstruction, not " +
                            kernelName(density.kernel()));
    const CameraRays rays(camera, density);
    const double scale = rays.pixelMeasure() / density.totalMass();
    std::vector<uint64_t> segments(size_t(workerCount()), 0);
    BaselineImage result;
    // The cell walk of the numerical reference is Siddon's traversal for the
    // box, whose cells are the voxels.
    result.intensity = forEachPixel(camera.size(), [&](int u, int v, int worker) {
        CellRay ray;
        if (!rays.ray({u + 0.5, v + 0.5}, &ray)) return 0.0;
        return integrateRay(density, ray, &segments[size_t(worker)]) * scale;
    });
    for (uint64_t s : segments) result.samples += s;
    return result;
}

}  // namespace mcvr
