#pragma once
// A volume read front to back in slabs of whole z-slices. Preprocessing walks
// the volume this way (a first pass for the voxel CDF, a second to place the
// samples), so a volume never has to fit in memory at once.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/util/uninitialized.h"
#include "core/volume/volume_info.h"

namespace mcvr {

/// What a reader does with a negative sample: refuse the file (the
/// default: a negative value is no density), clamp it to 0
/// (--clamp-negative), or keep it for a density mapping to map.
enum class NegativeSamples { Refuse, Clamp, Keep };

/// Sequential reader of a volume's z-slices as non-negative float densities.
class SlabSource {
  public:
    virtual ~SlabSource() = default;

    virtual const VolumeInfo& info() const = 0;

    /// Reads the next `slices` z-slices (fewer at the end of the volume) into
    /// `out`, which must hold at least slices * nx * ny floats, x fastest.
    /// Returns the number of slices read; 0 once the volume is exhausted.
    /// Throws VolumeError (naming the file and slice) on truncated or
    /// corrupt data, on non-finite samples, and on negative ones unless the
    /// source was opened to clamp or keep them.
    virtual int64_t read(int64_t slices, std::span<float> out) = 0;

    /// The next `slices` z-slices (fewer at the end) where the source holds
    /// them as floats already, as read() would give them but without the
    /// copy; valid until the source is destroyed. Empty when the source has
    /// to decode them (call read() then) or is exhausted. Advances as read().
    virtual std::span<const float> readInPlace(int64_t slices) {
        (void)slices;
        return {};
    }

    /// Starts again at slice 0, for another pass.
    virtual void rewind() = 0;

    /// The values behind `densities`, the slab this source gave last: what
    /// they were before a density mapping made them densities, the values
    /// a volume's content hash is of. `densities` itself for a source that
    /// maps nothing.
    virtual std::span<const float> valuesBehind(std::span<const float> densities) const {
        return densities;
    }
};

/// A volume held in memory: phantoms, tests, the bench command, which
/// reads a file once and preprocesses it many times, and the server's held
/// volumes, whose samples every build reading them shares.
class InMemoryVolume final : public SlabSource {
  public:
    InMemoryVolume(VolumeInfo info, std::vector<float> samples);
    InMemoryVolume(VolumeInfo info, std::shared_ptr<const std::vector<float>> samples);

    const VolumeInfo& info() const override { return info_; }
    int64_t read(int64_t slices, std::span<float> out) override;
    std::span<const float> readInPlace(int64_t slices) override;
    void rewind() override { nextSlice_ = 0; }

    std::span<const float> samples() const { return *samples_; }
    /// The samples, for another InMemoryVolume to share.
    const std::shared_ptr<const std::vector<float>>& shared() const { return samples_; }
    float at(int64_t i, int64_t j, int64_t k) const {
        return (*samples_)[static_cast<size_t>((k * info_.dims[1] + j) * info_.dims[0] + i)];
    }

  private:
    VolumeInfo info_;
    std::shared_ptr<const std::vector<float>> samples_;
    int64_t nextSlice_ = 0;
};

/// The next `slices` z-slices of `source` (fewer at the end, none once it
/// is exhausted): in place where the source holds them, else read into
/// `buffer`, which grows to hold them (see resizeSlab). A pass over an
/// in-memory volume then costs no copy of it.
std::span<const float> readSlices(SlabSource& source, int64_t slices,
                                  UninitializedVector<float>& buffer);

/// Reads every slice of `source` into memory (from its current position to
/// the end, after a rewind); with `values`, also the values behind the
/// densities (SlabSource::valuesBehind), which differ for a mapped volume.
/// Throws VolumeError naming the volume when the memory cannot be had.
std::unique_ptr<InMemoryVolume> readAll(SlabSource& source, std::vector<float>* values = nullptr);

/// `buffer` resized to hold `slices` z-slices of `info`. Throws VolumeError
/// naming the volume and the memory asked for when the allocation fails,
/// where a bare std::bad_alloc would say neither.
void resizeSlab(UninitializedVector<float>& buffer, int64_t slices, const VolumeInfo& info);

}  // namespace mcvr
