#pragma once
// The slabs of a DICOM series: each slice file decoded by GDCM (which
// decodes the JPEG, JPEG-LS, JPEG 2000 and RLE transfer syntaxes itself)
// when its slab is asked for, so that one slice's pixel data is the most a
// read holds beyond the caller's slab.

#include <filesystem>
#include <memory>
#include <vector>

#include "core/volume/slab_source.h"
#include "core/volume_io/dicom_series.h"

namespace mcvr {

class DicomVolume final : public SlabSource {
  public:
    DicomVolume(DicomSeries series, NegativeSamples negatives);

    const VolumeInfo& info() const override { return series_.info; }
    /// As SlabSource::read; throws VolumeError naming the slice file when
    /// its pixel data is truncated, cannot be decoded (naming the transfer
    /// syntax) or does not hold rows x columns samples of the series' bits.
    int64_t read(int64_t slices, std::span<float> out) override;
    void rewind() override { nextSlice_ = 0; }

  private:
    void decodeSlice(int64_t k, std::span<float> out);

    DicomSeries series_;
    NegativeSamples negatives_;
    std::vector<char> pixels_;  ///< one slice's decoded pixel data
    int64_t nextSlice_ = 0;
};

/// Reads the series in `folder` (scanDicomSeries) for slab reading.
std::unique_ptr<SlabSource> openDicomSeries(const std::filesystem::path& folder,
                                            NegativeSamples negatives);

}  // namespace mcvr
