#pragma once
// Siddon's exact radiological path (1985): one ray through each pixel's
// centre, cut at every voxel face it crosses, each piece's length times its
// voxel's value. That is the exact line integral of the box (nearest)
// reconstruction, so the only error left is the single ray per pixel.

#include "core/reference/baseline_image.h"
#include "core/reference/reconstructed_density.h"
#include "core/render/camera.h"

namespace mcvr {

/// Orthographic or perspective (the pyramid's depth^2 weight is integrated
/// exactly on each piece). `samples` counts the voxel pieces of all rays.
/// Throws ArgumentError when `density` is not a box reconstruction.
/// Multithreaded over rows.
BaselineImage siddonImage(const ReconstructedDensity& density, const Camera& camera);

}  // namespace mcvr
