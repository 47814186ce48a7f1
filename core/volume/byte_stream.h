#pragma once
// A forward-only source of bytes that can start again: the one thing the
// volume readers need from a file, a decompressor or, in tests, a string.

#include <cstddef>
#include <cstdint>
#include <istream>
#include <memory>
#include <span>
#include <string>

namespace mcvr {

/// Sequential bytes with a restart.
class ByteStream {
  public:
    virtual ~ByteStream() = default;

    /// Fills `out` and returns out.size(), or fewer only where the data ends.
    /// Throws VolumeError on a read error or corrupt data.
    virtual size_t read(std::span<std::byte> out) = 0;

    /// Starts again at the first byte.
    virtual void rewind() = 0;
};

/// The bytes of a std::istream from a start offset to its end (a file opened
/// in binary mode, or a std::istringstream in tests).
class IstreamByteStream final : public ByteStream {
  public:
    /// `name` is used in error messages (the file's path).
    IstreamByteStream(std::unique_ptr<std::istream> in, int64_t start, std::string name);

    size_t read(std::span<std::byte> out) override;
    void rewind() override;

  private:
    std::unique_ptr<std::istream> in_;
    int64_t start_;
    std::string name_;
};

/// Opens `file` in binary mode at byte `start`; throws VolumeError naming
/// `owner` (the header that refers to it) when it cannot be opened.
std::unique_ptr<ByteStream> openFileStream(const std::string& owner, const std::string& file,
                                           int64_t start);

}  // namespace mcvr
