#include "core/reference/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/common.hpp>

#include "core/reference/camera_rays.h"
#include "core/reference/kernel_cells.h"
#include "core/reference/pixel_loop.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

/// The sum of f (times t^2 in perspective) at the step midpoints, times the step.
double marchRay(const ReconstructedDensity& density, const CellRay& ray, double step,
                uint64_t* samples) {
    const double dt = step / ray.worldPerT;
    const auto count = uint64_t(std::ceil((ray.tMax - ray.tMin) / dt));
    const glm::dvec3 lo = density.supportLo(), hi = density.supportHi() - 1.0;
    TentCell cell;
    double sum = 0.0;
    uint64_t taken = 0;
    for (uint64_t k = 0; k < count; ++k) {
        const double t = ray.tMin + (double(k) + 0.5) * dt;
        // Past tMax the ray has left the support, where f is 0.
        if (t > ray.tMax) break;
        const glm::dvec3 c = ray.origin + t * ray.direction;
        const glm::dvec3 corner = glm::clamp(glm::floor(c), lo, hi);
        cell.load(density, int64_t(corner.x), int64_t(corner.y), int64_t(corner.z));
        const double f = cell(c - corner);
        sum += ray.depthWeighted ? f * t * t : f;
        ++taken;
    }
    *samples += taken;
    return sum * dt;
}

}  // namespace

BaselineImage rayCastImage(const ReconstructedDensity& density, const Camera& camera,
                           const RayCastOptions& options) {
    if (density.kernel() != KernelType::Tent)
        throw ArgumentError(
            "the ray caster interpolates trilinearly: it needs the tent kernel, not " +
            kernelName(density.kernel()));
    if (!(options.step > 0.0 && options.step <= 64.0))
        throw ArgumentError("ray-casting step " + std::to_string(options.step) +
                            " voxels: expected more than 0 and at most 64");
    const VolumeInfo& info = density.info();
    const double step = options.step * std::min({info.spacing.x, info.spacing.y, info.spacing.z});
    const CameraRays rays(camera, density);
    const double scale = rays.pixelMeasure() / density.totalMass();
    std::vector<uint64_t> samples(size_t(workerCount()), 0);
    BaselineImage result;
    result.intensity = forEachPixel(camera.size(), [&](int u, int v, int worker) {
        CellRay ray;
        if (!rays.ray({u + 0.5, v + 0.5}, &ray)) return 0.0;
        return marchRay(density, ray, step, &samples[size_t(worker)]) * scale;
    });
    for (uint64_t s : samples) result.samples += s;
    return result;
}

}  // namespace mcvr
