#pragma once
// The second pass of each sampler, behind preprocess(). Internal to
// core/sampling; tests reach the samplers through preprocess(), and compare
// them with the straightforward versions declared at the end.

#include "core/sampling/preprocess.h"

namespace mcvr {

/// Slices per slab for a memory budget: at least one, at most the volume.
int64_t slicesPerSlab(const VolumeInfo& info, size_t slabBytes);

/// The cumulative method of Sec. 3 (Monte Carlo) and Sec. 7 (hybrid): pick a
/// voxel by inverting the voxel CDF at r_k, then add a kernel offset.
void sampleCumulative(SlabSource& source, const SliceMasses& masses,
                      const PreprocessOptions& options, PointCloud& cloud);

/// The quasi-Monte Carlo method of Sec. 6: Halton points through the exact
/// conditional inverse CDFs of the reconstructed density.
void sampleConditional(SlabSource& source, const SliceMasses& masses,
                       const PreprocessOptions& options, PointCloud& cloud);

/// sampleConditional one sample at a time, in sorted order, each stored at
/// its generation index as soon as it is made: the definition that the
/// batched and reordered sampleConditional reproduces bit for bit. Far slower.
void sampleConditionalDirect(SlabSource& source, const SliceMasses& masses,
                             const PreprocessOptions& options, PointCloud& cloud);

/// The hybrid method of sampleCumulative with each sample stored at its
/// generation index as soon as it is placed, instead of in sorted order and
/// then moved: the reference for tests.
void sampleHybridDirect(SlabSource& source, const SliceMasses& masses,
                        const PreprocessOptions& options, PointCloud& cloud);

}  // namespace mcvr
