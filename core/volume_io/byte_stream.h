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

/// The bytes of a file from a start offset to its end, with the kernel told
/// to fetch the next stretch ahead of the reader (posix_fadvise WILLNEED),
/// so that reading the next slab from disk overlaps the work on this one:
/// a volume larger than the page cache is read at the disk's speed.
class FileByteStream final : public ByteStream {
  public:
    /// Throws VolumeError naming `owner` (the header that refers to the
    /// file) when it cannot be opened.
    FileByteStream(const std::string& owner, const std::string& file, int64_t start);
    ~FileByteStream() override;
    FileByteStream(const FileByteStream&) = delete;
    FileByteStream& operator=(const FileByteStream&) = delete;

    size_t read(std::span<std::byte> out) override;
    void rewind() override;

  private:
    void fetchAhead();

    int fd_ = -1;
    int64_t start_ = 0;
    int64_t position_ = 0;
    int64_t fetched_ = 0;  ///< the end of what the kernel was asked to fetch
    std::string name_;
};

/// Opens `file` (a FileByteStream) at byte `start`; throws VolumeError naming
/// `owner` (the header that refers to it) when it cannot be opened.
std::unique_ptr<ByteStream> openFileStream(const std::string& owner, const std::string& file,
                                           int64_t start);

}  // namespace mcvr
