#pragma once
// A volume whose values a density mapping turns into densities as each
// slab is read: what openVolume gives for a mapping. It keeps the values of
// the last slab (a second slab in memory), because a volume's content hash
// is of its values, whatever mapping a cloud of it was drawn with.

#include <memory>

#include "core/util/uninitialized.h"
#include "core/volume/density_mapping.h"
#include "core/volume/slab_source.h"

namespace mcvr {

class MappedVolume final : public SlabSource {
  public:
    /// Maps the values `values` gives (a source opened to keep negative
    /// values) with `mapping`. A rescale without a transfer leaves negative
    /// results to the rule of CONVENTIONS.md: refused, or clamped to 0 when
    /// `clampNegative`. Throws ArgumentError for a mapping that cannot be
    /// used (DensityMapping::problem).
    MappedVolume(std::unique_ptr<SlabSource> values, const DensityMapping& mapping,
                 bool clampNegative);

    const VolumeInfo& info() const override { return info_; }
    /// As SlabSource::read; also throws VolumeError at the end of a pass
    /// from slice 0 in which the mapping gave no sample a density.
    int64_t read(int64_t slices, std::span<float> out) override;
    void rewind() override;
    std::span<const float> valuesBehind(std::span<const float> densities) const override;

  private:
    void watchPass(std::span<const float> values, std::span<const float> densities);

    std::unique_ptr<SlabSource> values_;
    VolumeInfo info_;
    NegativeSamples negatives_;
    UninitializedVector<float> slab_;  ///< the values of the last slab
    size_t lastCount_ = 0;
    int64_t nextSlice_ = 0;
    bool passHasDensity_ = false;
    float passMin_ = 0.0f, passMax_ = 0.0f;  ///< the values' range while no density was seen
};

}  // namespace mcvr
