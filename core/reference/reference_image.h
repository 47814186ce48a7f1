#pragma once
// The ground truth of an evaluation: the exact image I_uv of CONVENTIONS.md
// by the closed form where it applies (orthographic views along a volume
// axis, axis_projection.h) and by the numerical integrator everywhere else
// (numerical_image.h), with a note of which one was used.

#include <vector>

#include "core/reference/numerical_image.h"
#include "core/render/camera.h"
#include "core/sampling/kernel.h"
#include "core/volume/slab_source.h"

namespace mcvr {

struct ReferenceImage {
    std::vector<double> intensity;  ///< W * H values, row 0 at the top
    bool closedForm = false;        ///< false: numerical, with its stated error
};

/// Whether exactAxisImage accepts the camera: orthographic, with forward,
/// right and up each along a world axis.
bool closedFormApplies(const Camera& camera);

/// Throws VolumeError for samples that are not densities or no mass.
ReferenceImage referenceImage(const InMemoryVolume& volume, KernelType kernel, const Camera& camera,
                              const NumericalImageOptions& options = {});

}  // namespace mcvr
