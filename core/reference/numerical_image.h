#pragma once
// The exact normalized image I_uv = integral over V_uv of f / integral of f
// for any view, orthographic or perspective, by numerical integration: the
// ground truth where the closed form of axis_projection.h does not apply.
//
// Each pixel is integrated with N x N rays at the centres of an N x N grid
// of sub-squares (the midpoint rule over the pixel), and each ray exactly
// (ray_integral.h), so the only error is the midpoint rule's over the pixel.
// For the tent and the B-spline the ray integral is a continuous, piecewise
// smooth function of the ray's position and the midpoint rule's error is
// c h^2 + o(h^2) in the sub-square side h; Richardson extrapolation from the
// N/2 grid, (4 I_N - I_{N/2}) / 3, removes the h^2 term. For the box the ray
// integral jumps across voxel faces and the error is O(h) with no regular
// leading term: no extrapolation. Nor for the tent when the image axes run
// along world axes (see numerical_image.cpp).
//
// The errors each kernel and grid reach (within a few thousandths of a gray
// level for the tent and the B-spline at the default, about 0.2 for the box
// at N = 32) are what numerical_image_test holds, against the closed form on
// axis views and against a much finer grid on oblique ones. The default
// (N = 4, extrapolated: 20 rays a pixel) is the cheapest setting that
// reaches them.

#include <functional>
#include <vector>

#include "core/reference/camera_rays.h"
#include "core/reference/reconstructed_density.h"
#include "core/render/camera.h"

namespace mcvr {

struct NumericalImageOptions {
    /// N: rays per pixel side (N^2 per pixel), at least 1; even to extrapolate.
    int subpixels = 4;
    /// Richardson extrapolation from the N/2 grid where it applies (see
    /// above; ignored for odd N).
    bool extrapolate = true;
};

/// Whether numericalImage extrapolates for this kernel, camera and options.
bool numericalImageExtrapolates(KernelType kernel, const Camera& camera,
                                const NumericalImageOptions& options);

/// The exact integral along a ray of a density the rule integrates.
using RayIntegral = std::function<double(const CellRay&)>;

/// The pixel rule above over any exact ray integral, for densities that
/// break where `kernel` does (the tent's rule for any piecewise trilinear
/// one): W * H pixel means of the ray integrals times `scale`. Throws
/// ArgumentError for subpixels outside [1, 1024]. Multithreaded over rows.
std::vector<double> pixelRuleImage(const Camera& camera, const CameraRays& rays,
                                   const RayIntegral& integral, KernelType kernel, double scale,
                                   const NumericalImageOptions& options);

/// W * H values, row 0 at the top, x fastest. Values sum to the share of the
/// mass inside the pixels' prisms (or, in perspective, pyramids, which start
/// at the camera's near distance). Throws ArgumentError for subpixels < 1.
/// Multithreaded over rows.
std::vector<double> numericalImage(const ReconstructedDensity& density, const Camera& camera,
                                   const NumericalImageOptions& options = {});

/// The same from the samples; throws VolumeError as ReconstructedDensity does.
std::vector<double> numericalImage(const InMemoryVolume& volume, KernelType kernel,
                                   const Camera& camera, const NumericalImageOptions& options = {});

}  // namespace mcvr
