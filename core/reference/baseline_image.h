#pragma once
// What a classical baseline renderer returns: an estimate of the normalized
// image I_uv of CONVENTIONS.md and the work it took, counted the way such
// renderers are usually compared (samples of the volume taken along all rays).

#include <cstdint>
#include <vector>

namespace mcvr {

struct BaselineImage {
    /// W * H values, row 0 at the top, x fastest; estimates of I_uv.
    std::vector<double> intensity;
    /// Interpolated samples (ray casting) or voxel segments (Siddon) over all rays.
    uint64_t samples = 0;
};

}  // namespace mcvr
