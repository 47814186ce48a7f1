#pragma once
// The residuals d_i = v_i - g(x_i) of a volume against its coarse grid, as
// a volume of one sign's part, max(+d, 0) or max(-d, 0): what the samplers
// draw a residual cloud's positive and negative samples from. Read slab by
// slab like the volume under it, so no pass holds more of it.

#include <cstdint>
#include <span>

#include "core/sampling/coarse_grid.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// The masses a residual cloud is drawn with, in voxel units (sums of
/// samples): F of the density and D = positive + negative of the residuals.
struct ResidualMasses {
    double density = 0.0;   ///< F = sum of v_i
    double positive = 0.0;  ///< sum of max(d_i, 0)
    double negative = 0.0;  ///< sum of max(-d_i, 0)
    double residual() const { return positive + negative; }
};

class ResidualSource final : public SlabSource {
  public:
    /// The part of sign `sign` (+1 or -1) of `volume`'s residuals against
    /// `grid`; both must outlive the source.
    ResidualSource(SlabSource& volume, const CoarseGrid& grid, int sign);

    const VolumeInfo& info() const override { return volume_.info(); }
    int64_t read(int64_t slices, std::span<float> out) override;
    void rewind() override;

  private:
    SlabSource& volume_;
    const CoarseGrid& grid_;
    float sign_;
    int64_t nextSlice_ = 0;
    std::vector<float> predicted_;
};

/// One pass from slice 0 over `volume` (forEachSlab): F and both parts of D.
ResidualMasses measureResiduals(SlabSource& volume, const CoarseGrid& grid);

}  // namespace mcvr
