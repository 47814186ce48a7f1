#pragma once
// The digitally reconstructed radiograph (DRR) as most tools compute it: one
// ray through each pixel's centre, the trilinear (tent) reconstruction
// sampled at regular steps along it, and the sum times the step. Scaled by
// the pixel's area (times depth^2 in perspective) and divided by the volume's
// mass it estimates the same I_uv as every renderer here; its errors are the
// step's (aliasing along the ray) and the single ray's (no integration over
// the pixel's area).

#include "core/reference/baseline_image.h"
#include "core/reference/reconstructed_density.h"
#include "core/render/camera.h"

namespace mcvr {

struct RayCastOptions {
    /// Distance between samples along a ray in units of the smallest voxel
    /// spacing; in (0, 64].
    double step = 0.5;
};

/// Orthographic or perspective. Samples sit at the midpoints of the steps
/// that cover the ray's part inside the kernel's support. Throws
/// ArgumentError when `density` is not a tent reconstruction or the step is
/// out of range. Multithreaded over rows.
BaselineImage rayCastImage(const ReconstructedDensity& density, const Camera& camera,
                           const RayCastOptions& options = {});

}  // namespace mcvr
