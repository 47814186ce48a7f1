#pragma once
// The quasi-Monte Carlo and hybrid samplers generate their samples in sorted
// order j (the order of H2(k) = j / 2^m, in which z or the voxel CDF target
// grows) but a cloud stores them in generation order k = reverse_m(j).
// Storing each sample directly at k scatters the stores over the whole
// cloud, one cache and TLB miss each; instead the samplers store sample j at
// index j - 1 and this pass moves every sample to k - 1 at once. It works on
// pairs of tiles of 2^q x 2^q samples, after Carter and Gatlin ("Towards an
// optimal bit-reversal permutation program", FOCS 1998): the rows of a tile
// are contiguous in memory and so are the rows it lands on, so every cache
// line is read once and written once.

#include <cstddef>
#include <span>

#include "core/cloud/point_cloud.h"

namespace mcvr {

/// Moves the element at index j - 1 to index reverse_m(j) - 1, for every j in
/// [1, 2^m), in an array of 2^m - 1 elements of `elementBytes` bytes (6 or 12).
/// Bit reversal is an involution: applying it twice restores the array.
void permuteBitReversed(std::span<std::byte> elements, size_t elementBytes, int m);

/// The same on a cloud's positions: the cloud holds 2^m - 1 samples, sample j
/// at index j - 1, and no attributes.
void sortedToGenerationOrder(PointCloud& cloud);

}  // namespace mcvr
