#pragma once
// The sample bytes of a volume as one stream, whatever the files they come
// from: each segment (a file, or a range of one) is opened in turn, inflated
// if compressed, and cut to the bytes its header promises.

#include <memory>
#include <string>
#include <vector>

#include "core/volume_io/byte_stream.h"
#include "core/volume_io/data_layout.h"

namespace mcvr {

/// Concatenated sample bytes of resolved segments; one file open at a time.
class SegmentStream final : public ByteStream {
  public:
    /// `owner` is the header's path, named in every message.
    SegmentStream(std::string owner, DataEncoding encoding, std::vector<ResolvedSegment> segments);

    /// Returns fewer bytes than asked only where a segment's data ends early
    /// (then the stream stays ended). Throws VolumeError when compressed data
    /// holds more than its segment should, since a header that undercounts
    /// the data is as wrong as one that overcounts it.
    size_t read(std::span<std::byte> out) override;
    void rewind() override;

  private:
    void openSegment();
    void closeSegment();
    void discard(int64_t bytes);

    std::string owner_;
    DataEncoding encoding_;
    std::vector<ResolvedSegment> segments_;
    std::unique_ptr<ByteStream> current_;
    size_t index_ = 0;
    int64_t remaining_ = 0;  ///< sample bytes still to come from the open segment
    bool ended_ = false;
};

}  // namespace mcvr
