#pragma once
// The numerically integrated image that shaded and depth-cued estimators
// are measured against, for orthographic views along a volume axis:
// per pixel and channel the integral over the pixel's prism of f s_c d,
// divided by the integral of f (CONVENTIONS.md), with the exact normal
// -grad f / |grad f| of the reconstruction (no 16-bit encoding).
//
// Quadrature: a tensor product of Gauss-Legendre rules on pieces of each
// axis cut at every half voxel (where the kernels' pieces join) and, on the
// image axes, at every pixel edge, so that no rule straddles a pixel and the
// polynomial parts of f are integrated exactly; what remains inexact are
// the kinks of max(0, n . w) and of the linear depth cue.

#include <vector>

#include "core/render/camera.h"
#include "core/sampling/kernel.h"
#include "core/shading/shading_scene.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// Per pixel and channel (interleaved, row 0 at the top): the first and
/// second moments of the weight w over the pixel's prism.
struct WeightedReference {
    int channels = 1;
    std::vector<double> mean;  ///< integral of f w over the prism / integral of f: what I estimates
    std::vector<double> second;  ///< integral of f w^2 over the prism / integral of f

    /// Variance of one pixel's estimate from M samples: (second - mean^2) / M.
    double variance(size_t index, double samples) const {
        return (second[index] - mean[index] * mean[index]) / samples;
    }
};

/// The reference for `camera` (orthographic, forward, right and up along
/// world axes; otherwise ArgumentError), weights s_c d of `scene` in three
/// channels, or d alone in one channel (`channels` = 1), with `nodes`
/// Gauss-Legendre nodes (1 .. 8) per piece of each axis. Throws VolumeError
/// for a volume without mass.
WeightedReference shadedAxisImage(const InMemoryVolume& volume, KernelType kernel,
                                  const Camera& camera, const ShadingScene& scene, int channels,
                                  int nodes = 3);

}  // namespace mcvr
