#pragma once
// The attribute pass that gives a cloud its normals for shading. It runs
// after sampling, for every method, and needs nothing from the sampler but
// the positions it stored: the sample indices are bucketed by (z slice,
// y row) with one counting sort (4 bytes a sample), then the density is
// read again slab by slab with a halo of slices (the kernel's reach plus
// one for the central differences), and each sample's gradient is
// interpolated from the gradients at the grid points of its slab.

#include <cstdint>
#include <functional>

#include "core/cloud/point_cloud.h"
#include "core/cloud/sample_attribute.h"
#include "core/volume/slab_source.h"

namespace mcvr {

struct NormalPassOptions {
    /// Bound on the bytes of volume data held at once (density and
    /// gradients, 16 bytes per voxel); at least one slab's worth is held.
    size_t slabBytes = size_t(64) << 20;
    /// Samples bucketed at once; a larger cloud takes one pass over the
    /// volume per batch. At most 2^32 - 1 (the indices are 32-bit).
    uint64_t batchSamples = 0xFFFFFFFFu;
    /// Called with the fraction done.
    std::function<void(double fraction)> progress;
};

/// Stores n = -grad f / |grad f| at every sample's stored position as the
/// attribute "normal_oct16" (kNoNormal where the gradient is zero), adding
/// the attribute when the cloud lacks it. grad f is the reconstruction,
/// with the cloud's kernel, of the central differences of grid_gradient.h.
/// `density` must be the volume the cloud was drawn from: ArgumentError for
/// other dims or spacing, or (after the first pass) for samples that do not
/// hash to densityVolumeHash() of the header, when the header has one.
/// Throws VolumeError as the source does; the source is rewound at the end.
void addNormals(PointCloud& cloud, SlabSource& density, const NormalPassOptions& options = {});

}  // namespace mcvr
