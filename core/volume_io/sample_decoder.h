#pragma once
// Turns stored samples (any ScalarType, either byte order) into float
// densities and enforces the contract of CONVENTIONS.md: densities are finite
// and non-negative, or a file is refused unless told to clamp negatives.

#include <cstddef>
#include <cstdint>
#include <span>

#include "core/volume/slab_source.h"
#include "core/volume/volume_info.h"

namespace mcvr {

/// Whether samples stored with the given byte order must be swapped here.
bool needsByteSwap(bool bigEndian);

/// Converts bytes.size() / scalarBytes(type) samples into `out` (which must
/// hold that many), swapping each sample's bytes first when `swap` is set.
void decodeSamples(std::span<const std::byte> bytes, ScalarType type, bool swap,
                   std::span<float> out);

/// Replaces each sample v by rescale.apply(v), in float.
void rescaleSamples(std::span<float> samples, const Rescale& rescale);

/// Checks decoded samples that start at voxel index `firstVoxel` of `info`.
/// A negative sample throws VolumeError naming the file, the voxel (i, j, k)
/// and the value, unless `negatives` says to clamp it (to 0) or keep it;
/// NaN and infinity always throw. Unsigned types without a rescale need no
/// check and cost nothing.
void checkSamples(std::span<float> samples, const VolumeInfo& info, int64_t firstVoxel,
                  NegativeSamples negatives);
/// checkSamples for samples of any origin (rescaled, mapped): no type is
/// taken to rule out negative values.
void checkDensities(std::span<float> samples, const VolumeInfo& info, int64_t firstVoxel,
                    NegativeSamples negatives);

}  // namespace mcvr
