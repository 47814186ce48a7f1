#pragma once
// Within a chunk, the order of the samples carries no information: a chunk
// is a set of independent samples. Samplers exploit that to write each
// chunk in whatever order is cheapest (sorted by voxel, which keeps memory
// access local), then shuffle every chunk so that a prefix ending inside a
// chunk is again a uniformly random, unbiased subset.

#include <cstdint>

#include "core/cloud/point_cloud.h"

namespace mcvr {

/// Uniformly shuffles the samples (positions and attributes together)
/// inside each chunk of header().chunkSamples, deterministically for `seed`;
/// `vectorLoops` as in PreprocessOptions (the same order either way).
void shuffleWithinChunks(PointCloud& cloud, uint64_t seed, bool vectorLoops = true);

}  // namespace mcvr
