#pragma once
// Decompresses a gzip or zlib stream on the fly with zlib's inflate, through
// fixed-size buffers, so that a compressed volume is never held whole.

#include <memory>
#include <string>
#include <vector>

#include "core/volume_io/byte_stream.h"

namespace mcvr {

/// The decompressed bytes of a gzip (also multi-member) or zlib stream.
class InflateStream final : public ByteStream {
  public:
    /// `name` is used in error messages (the file and header).
    InflateStream(std::unique_ptr<ByteStream> compressed, std::string name);
    ~InflateStream() override;

    /// Returns fewer bytes than asked where the stream ends, also where the
    /// compressed data stops before its end marker (a truncated file): the
    /// caller, which knows how much it expects, reports that. Throws
    /// VolumeError with zlib's message on corrupt data.
    size_t read(std::span<std::byte> out) override;
    /// Restarts decompression from the first compressed byte.
    void rewind() override;

  private:
    struct Zlib;

    void refill();
    bool startNextMember();
    [[noreturn]] void fail(int code) const;

    std::unique_ptr<ByteStream> source_;
    std::string name_;
    std::unique_ptr<Zlib> zlib_;
    std::vector<std::byte> input_;
    int64_t produced_ = 0;
    bool sourceEnded_ = false;
    bool finished_ = false;
};

}  // namespace mcvr
