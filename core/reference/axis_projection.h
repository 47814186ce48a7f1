#pragma once
// The exact normalized image I_uv = integral over V_uv of f / integral of f
// for orthographic views along a volume axis: the ground truth every X-ray
// estimator of such a view is measured against.

#include <vector>

#include "core/render/camera.h"
#include "core/sampling/kernel.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// W * H values, row 0 at the top, x fastest, for the density of `volume`
/// reconstructed with `kernel`, seen by `camera`. The camera must be
/// orthographic with forward, right and up each along a world axis (azimuth a
/// multiple of 90 degrees, elevation 0 or +-90); otherwise ArgumentError.
/// Throws VolumeError for negative or non-finite samples or no mass at all.
/// The values sum to the share of the mass inside the window (1 when the
/// kernel's support is framed). Cost: one pass over the samples, then two
/// separable passes of O(n W k) and O(W H k), with n the voxels along the
/// image's up axis and k those a pixel's kernel footprint covers.
std::vector<double> exactAxisImage(const InMemoryVolume& volume, KernelType kernel,
                                   const Camera& camera);

}  // namespace mcvr
