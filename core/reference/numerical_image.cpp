#include "core/reference/numerical_image.h"

#include <cmath>
#include <string>

#include "core/reference/camera_rays.h"
#include "core/reference/pixel_loop.h"
#include "core/reference/ray_integral.h"
#include "core/util/error.h"

namespace mcvr {

namespace {

/// The mean of the ray integrals at the centres of an n x n grid over pixel (u, v).
double midpointRule(const CameraRays& rays, const RayIntegral& integral, int u, int v, int n) {
    double sum = 0.0;
    CellRay ray;
    for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
            const glm::dvec2 at(u + (a + 0.5) / n, v + (b + 0.5) / n);
            if (rays.ray(at, &ray)) sum += integral(ray);
        }
    return sum / (double(n) * n);
}

bool alongWorldAxis(const glm::dvec3& v) {
    constexpr double kTolerance = 1e-9;
    int zeros = 0;
    for (int a = 0; a < 3; ++a) zeros += std::abs(v[a]) < kTolerance;
    return zeros == 2;
}

/// Where the image axes run along world axes the tent's kinks (the
/// projections of the cell edges) are parallel to the pixel edges and sit at
/// the same place in every pixel: the midpoint rule's h^2 term then depends
/// on N through those positions, and extrapolating can double the error
/// (numerical_image_test's axis views of a random volume).
bool extrapolationApplies(KernelType kernel, const Camera& camera, int n) {
    if (n % 2 != 0 || kernel == KernelType::Box) return false;
    return kernel != KernelType::Tent ||
           !(alongWorldAxis(camera.right()) && alongWorldAxis(camera.up()));
}

}  // namespace

bool numericalImageExtrapolates(KernelType kernel, const Camera& camera,
                                const NumericalImageOptions& options) {
    return options.extrapolate && extrapolationApplies(kernel, camera, options.subpixels);
}

std::vector<double> pixelRuleImage(const Camera& camera, const CameraRays& rays,
                                   const RayIntegral& integral, KernelType kernel, double scale,
                                   const NumericalImageOptions& options) {
    const int n = options.subpixels;
    if (n < 1 || n > 1024)
        throw ArgumentError("numerical reference: " + std::to_string(n) +
                            " rays per pixel side given; expected 1 to 1024");
    const bool extrapolate = numericalImageExtrapolates(kernel, camera, options);
    return forEachPixel(camera.size(), [&](int u, int v, int) {
        const double fine = midpointRule(rays, integral, u, v, n);
        if (!extrapolate) return fine * scale;
        const double coarse = midpointRule(rays, integral, u, v, n / 2);
        return (4.0 * fine - coarse) / 3.0 * scale;
    });
}

std::vector<double> numericalImage(const ReconstructedDensity& density, const Camera& camera,
                                   const NumericalImageOptions& options) {
    const CameraRays rays(camera, density);
    const RayIntegral integral = [&density](const CellRay& ray) {
        uint64_t segments = 0;
        return integrateRay(density, ray, &segments);
    };
    return pixelRuleImage(camera, rays, integral, density.kernel(),
                          rays.pixelMeasure() / density.totalMass(), options);
}

std::vector<double> numericalImage(const InMemoryVolume& volume, KernelType kernel,
                                   const Camera& camera, const NumericalImageOptions& options) {
    return numericalImage(ReconstructedDensity(volume, kernel), camera, options);
}

}  // namespace mcvr
