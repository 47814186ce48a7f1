#pragma once
// The exact integral of the reconstructed density along one ray. Inside a
// unit cell of cell coordinates the kernel is one polynomial per axis, so
// along a straight line f is a polynomial in t of degree 3 * (kernel order
// - 1): 0 for the box, 3 for the tent, 9 for the cubic B-spline (2 more with
// the perspective weight t^2). Walking the cells the ray crosses (a 3-D DDA,
// Amanatides and Woo) and applying Gauss-Legendre with enough nodes in each
// therefore integrates exactly, up to rounding.

#include <cstdint>

#include "core/reference/camera_rays.h"
#include "core/reference/reconstructed_density.h"

namespace mcvr {

/// The integral of f(c(t)) (times t^2 when ray.depthWeighted) over
/// [ray.tMin, ray.tMax] in the ray's own parameter t (world length for
/// orthographic rays, depth for perspective ones). Adds the number of cells
/// the ray crossed to *segments.
double integrateRay(const ReconstructedDensity& density, const CellRay& ray, uint64_t* segments);

}  // namespace mcvr
