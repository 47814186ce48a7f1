#pragma once
// The one SlabSource behind every file reader: it pulls sample bytes from a
// ByteStream through a fixed buffer, decodes them to floats and checks them,
// so memory stays at the caller's slab plus that buffer whatever the volume.

#include <memory>
#include <vector>

#include "core/volume/slab_source.h"
#include "core/volume_io/byte_stream.h"
#include "core/volume_io/data_layout.h"

namespace mcvr {

/// Slabs of a volume read from its files (or any byte stream) on demand.
class StreamVolume final : public SlabSource {
  public:
    /// Reads the files a header described. Checks geometry and, for raw
    /// data, every file's size before returning (throws VolumeError).
    StreamVolume(const DataLayout& layout, NegativeSamples negatives);
    /// Reads the samples of `info` from `data` (an in-memory stream, say).
    /// `describedBy` names what promised the layout in messages. The
    /// samples are rescaled by info.rescale as they are decoded.
    StreamVolume(VolumeInfo info, std::unique_ptr<ByteStream> data, bool bigEndian,
                 NegativeSamples negatives, std::string describedBy = "header");

    const VolumeInfo& info() const override { return info_; }
    int64_t read(int64_t slices, std::span<float> out) override;
    void rewind() override;

  private:
    [[noreturn]] void failTruncated() const;

    VolumeInfo info_;
    std::string describedBy_;
    std::unique_ptr<ByteStream> data_;
    bool swap_;
    NegativeSamples negatives_;
    std::vector<std::byte> buffer_;
    int64_t nextSlice_ = 0;
    int64_t bytesRead_ = 0;
};

}  // namespace mcvr
