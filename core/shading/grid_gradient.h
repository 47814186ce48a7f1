#pragma once
// Central differences of the density at the grid points (CONVENTIONS.md):
// g_ijk = ((f_i+1 - f_i-1) / 2 sx, (f_j+1 - f_j-1) / 2 sy, (f_k+1 - f_k-1) / 2 sz),
// in density per millimetre, with f = 0 outside the volume (where the
// reconstructed density is 0 too). The reconstruction of these with the
// cloud's kernel is the gradient that normals and surface enhancement use.

#include <cstdint>

#include "core/shading/slice_window.h"

namespace mcvr {

/// g at every grid point of slice k, 3 floats per voxel, x fastest. The
/// window must hold slices k - 1 .. k + 1 (those inside the volume).
void gradientSlice(const SliceWindow& window, const VolumeInfo& info, int64_t k, float* out);

/// |g| at every grid point of slice k, one float per voxel.
void gradientMagnitudeSlice(const SliceWindow& window, const VolumeInfo& info, int64_t k,
                            float* out);

}  // namespace mcvr
