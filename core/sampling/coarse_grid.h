#pragma once
// The coarse volume of a residual cloud: knots on the fine voxel centres
// every K voxels along each axis (knot j at fine index K j, the last one at
// or past the last voxel) and g, their trilinear interpolant. Every fine
// cell lies inside one coarse cell, so g is trilinear on each fine cell, and
// the fine reconstruction of the values g(x_i) is g itself inside the grid:
// the density is then that reconstruction plus the one of the residuals
// d_i = v_i - g(x_i), exactly.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/volume/slab_source.h"

namespace mcvr {

/// How the knots' values are fitted to the fine samples.
enum class CoarseFit {
    TentMean,   ///< the mean under a tent of radius K about the knot
    BlockMean,  ///< the mean of the voxels nearest the knot, [K j - K/2, K j + K/2)
};
std::string coarseFitName(CoarseFit fit);  ///< "tent", "block"
CoarseFit parseCoarseFit(const std::string& name);

/// The coarse factors a residual cloud may use.
bool isResidualFactor(int factor);

/// Knots along an axis of n voxels: ceil((n - 1) / K) + 1.
int64_t coarseKnots(int64_t n, int factor);

/// The knots' values and the fine grid they predict.
struct CoarseGrid {
    int factor = 2;                        ///< K
    std::array<int64_t, 3> fine{0, 0, 0};  ///< the fine volume's dims
    std::array<int64_t, 3> dims{0, 0, 0};  ///< knots per axis
    std::vector<float> values;             ///< x fastest, dims[0] * dims[1] * dims[2]

    /// A grid of zero values for a fine volume of `fine` dims; throws
    /// ArgumentError for a factor isResidualFactor refuses.
    static CoarseGrid zero(const std::array<int64_t, 3>& fine, int factor);
    int64_t knotCount() const { return dims[0] * dims[1] * dims[2]; }
    float at(int64_t i, int64_t j, int64_t k) const {
        return values[static_cast<size_t>((k * dims[1] + j) * dims[0] + i)];
    }
};

/// Fits the knots to the volume in one pass from slice 0, slab by slab
/// (forEachSlab), and hashes the samples on the way (hashVolume()'s value,
/// into `volumeHash` when it is not null).
CoarseGrid fitCoarseGrid(SlabSource& source, int factor, CoarseFit fit,
                         std::string* volumeHash = nullptr);

/// g at the voxel centres of fine slice z: nx * ny values, x fastest, into
/// `out`. The one definition of g that the residuals and the coarse image
/// both use, so that they add up to the density to the last bit.
void predictSlice(const CoarseGrid& grid, int64_t z, std::span<float> out);

}  // namespace mcvr
