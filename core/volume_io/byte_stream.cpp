#include "core/volume_io/byte_stream.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/util/error.h"

namespace mcvr {

IstreamByteStream::IstreamByteStream(std::unique_ptr<std::istream> in, int64_t start,
                                     std::string name)
    : in_(std::move(in)), start_(start), name_(std::move(name)) {
    rewind();
}

size_t IstreamByteStream::read(std::span<std::byte> out) {
    if (out.empty() || in_->eof()) return 0;
    in_->read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(out.size()));
    if (in_->bad()) throw VolumeError(name_ + ": read error");
    return static_cast<size_t>(in_->gcount());
}

void IstreamByteStream::rewind() {
    in_->clear();
    in_->seekg(start_);
    if (!*in_)
        throw VolumeError(name_ + ": cannot seek to byte " + std::to_string(start_) +
                          " where the data starts");
}

namespace {

// Twice what a slab of the default --slab-mb holds: the next slab is on its
// way while this one is worked on.
constexpr int64_t kFetchAhead = int64_t(128) << 20;

}  // namespace

FileByteStream::FileByteStream(const std::string& owner, const std::string& file, int64_t start)
    : start_(start), name_(file) {
    fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {
        const std::string which = file == owner ? "" : " data file '" + file + "'";
        throw VolumeError(owner + ": cannot open" + which + " for reading (" +
                          std::strerror(errno) + ")");
    }
    ::posix_fadvise(fd_, 0, 0, POSIX_FADV_SEQUENTIAL);
    rewind();
}

FileByteStream::~FileByteStream() {
    if (fd_ >= 0) ::close(fd_);
}

size_t FileByteStream::read(std::span<std::byte> out) {
    size_t done = 0;
    while (done < out.size()) {
        const ssize_t n = ::read(fd_, out.data() + done, out.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw VolumeError(name_ + ": read error (" + std::strerror(errno) + ")");
        if (n == 0) break;
        done += size_t(n);
    }
    position_ += int64_t(done);
    fetchAhead();
    return done;
}

void FileByteStream::rewind() {
    if (::lseek(fd_, start_, SEEK_SET) != start_)
        throw VolumeError(name_ + ": cannot seek to byte " + std::to_string(start_) +
                          " where the data starts");
    position_ = fetched_ = start_;
    fetchAhead();
}

void FileByteStream::fetchAhead() {
    if (fetched_ >= position_ + kFetchAhead / 2) return;
    const int64_t from = std::max(fetched_, position_);
    fetched_ = position_ + kFetchAhead;
    ::posix_fadvise(fd_, from, fetched_ - from, POSIX_FADV_WILLNEED);
}

std::unique_ptr<ByteStream> openFileStream(const std::string& owner, const std::string& file,
                                           int64_t start) {
    return std::make_unique<FileByteStream>(owner, file, start);
}

}  // namespace mcvr
