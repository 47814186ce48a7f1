#pragma once
// The gradient magnitude of a density as a volume of its own, for surface
// enhancement (the paper's Sec. 5): the unchanged MC, QMC and hybrid
// samplers, given this source, draw samples from the reconstruction of |g|
// at the grid points instead of from the density, so that samples gather
// near iso-surfaces and thin out in homogeneous regions.

#include <string>

#include "core/shading/slice_window.h"
#include "core/volume/volume_hash.h"

namespace mcvr {

/// Yields |g| of grid_gradient.h at every grid point of `density`, slab by
/// slab, reading the density once per pass with one slice of halo on each
/// side (so it holds the requested slices plus two of density at once).
/// The geometry (info()) is the density's.
class GradientMagnitudeVolume final : public SlabSource {
  public:
    /// `density` must outlive the adapter; it is read from slice 0.
    explicit GradientMagnitudeVolume(SlabSource& density);

    const VolumeInfo& info() const override { return info_; }
    int64_t read(int64_t slices, std::span<float> out) override;
    void rewind() override;

    /// hashVolume() of the density (not of |g|), known once a pass has read
    /// every slice; empty before.
    const std::string& densityHash() const { return densityHash_; }

  private:
    VolumeInfo info_;
    SliceWindow window_;
    VolumeHasher hasher_;
    std::string densityHash_;
    int64_t next_ = 0;
};

}  // namespace mcvr
