#include "core/volume_io/mapped_volume.h"

#include <algorithm>
#include <cassert>
#include <sstream>

#include "core/util/error.h"
#include "core/volume_io/sample_decoder.h"

namespace mcvr {
namespace {

std::string number(float v) {
    std::ostringstream out;
    out.precision(9);
    out << v;
    return out.str();
}

}  // namespace

MappedVolume::MappedVolume(std::unique_ptr<SlabSource> values, const DensityMapping& mapping,
                           bool clampNegative)
    : values_(std::move(values)),
      info_(values_->info()),
      negatives_(clampNegative ? NegativeSamples::Clamp : NegativeSamples::Refuse) {
    if (const std::string why = mapping.problem(); !why.empty())
        throw ArgumentError("density mapping: " + why);
    info_.density = mapping;
}

int64_t MappedVolume::read(int64_t slices, std::span<float> out) {
    const int64_t sliceVoxels = info_.sliceVoxels();
    const int64_t want = std::min(slices, info_.dims[2] - nextSlice_);
    if (want <= 0) return 0;
    if (slab_.size() < size_t(want * sliceVoxels)) slab_.resize(size_t(want * sliceVoxels));
    const int64_t got = values_->read(want, slab_);
    const size_t count = size_t(got * sliceVoxels);
    assert(out.size() >= count);
    const std::span<float> densities = out.first(count);
    std::copy_n(slab_.data(), count, densities.data());
    info_.density.apply(densities);
    if (info_.density.transfer == DensityTransfer::None)
        checkDensities(densities, info_, nextSlice_ * sliceVoxels, negatives_);
    lastCount_ = count;
    watchPass(std::span<const float>(slab_).first(count), densities);
    nextSlice_ += got;
    return got;
}

void MappedVolume::rewind() {
    values_->rewind();
    nextSlice_ = 0;
    lastCount_ = 0;
}

std::span<const float> MappedVolume::valuesBehind(std::span<const float> densities) const {
    assert(densities.size() == lastCount_);
    (void)densities;
    return std::span<const float>(slab_).first(lastCount_);
}

// Only a pass that has seen no density yet looks at the values, for the
// range the error names; once one sample has a density, a slab costs one
// comparison.
void MappedVolume::watchPass(std::span<const float> values, std::span<const float> densities) {
    if (nextSlice_ == 0) {
        passHasDensity_ = false;
        passMin_ = values.empty() ? 0.0f : values[0];
        passMax_ = passMin_;
    }
    if (passHasDensity_) return;
    passHasDensity_ =
        std::any_of(densities.begin(), densities.end(), [](float d) { return d > 0; });
    if (!passHasDensity_ && !values.empty()) {
        const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
        passMin_ = std::min(passMin_, *lo);
        passMax_ = std::max(passMax_, *hi);
    }
    const int64_t sliceVoxels = info_.sliceVoxels();
    const bool last = nextSlice_ + int64_t(values.size()) / sliceVoxels == info_.dims[2];
    if (last && !passHasDensity_)
        throw VolumeError(info_.path + ": the density mapping (" + info_.density.describe() +
                          ") maps every sample to 0; the values run from " + number(passMin_) +
                          " to " + number(passMax_) +
                          ": choose a mapping that gives some of them a density");
}

}  // namespace mcvr
