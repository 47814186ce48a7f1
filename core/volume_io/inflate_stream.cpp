#include "core/volume_io/inflate_stream.h"

#include <algorithm>
#include <climits>

#include <zlib.h>

#include "core/util/error.h"

namespace mcvr {
namespace {

// Compressed bytes read from the file at a time.
constexpr size_t kInputBytes = size_t(1) << 16;
// 15: the largest window; +32: let zlib detect a gzip or a zlib header.
constexpr int kWindowBitsAutoDetect = 15 + 32;

}  // namespace

struct InflateStream::Zlib {
    z_stream z{};
};

InflateStream::InflateStream(std::unique_ptr<ByteStream> compressed, std::string name)
    : source_(std::move(compressed)),
      name_(std::move(name)),
      zlib_(std::make_unique<Zlib>()),
      input_(kInputBytes) {
    const int code = inflateInit2(&zlib_->z, kWindowBitsAutoDetect);
    if (code != Z_OK) fail(code);
}

InflateStream::~InflateStream() {
    inflateEnd(&zlib_->z);
}

void InflateStream::refill() {
    const size_t n = source_->read(input_);
    sourceEnded_ = n == 0;
    zlib_->z.next_in = reinterpret_cast<Bytef*>(input_.data());
    zlib_->z.avail_in = static_cast<uInt>(n);
}

// gzip allows several members one after the other (`cat a.gz b.gz`); bytes
// after the last member that do not start another one are ignored, as gzip
// itself does with trailing garbage.
bool InflateStream::startNextMember() {
    z_stream& z = zlib_->z;
    if (z.avail_in == 0 && !sourceEnded_) refill();
    if (z.avail_in == 0) return false;
    const bool gzipMagic = z.next_in[0] == 0x1f && (z.avail_in < 2 || z.next_in[1] == 0x8b);
    if (!gzipMagic) return false;
    const int code = inflateReset(&z);
    if (code != Z_OK) fail(code);
    return true;
}

size_t InflateStream::read(std::span<std::byte> out) {
    z_stream& z = zlib_->z;
    size_t done = 0;
    while (done < out.size() && !finished_) {
        if (z.avail_in == 0 && !sourceEnded_) refill();
        const size_t room = std::min<size_t>(out.size() - done, UINT_MAX);
        z.next_out = reinterpret_cast<Bytef*>(out.data() + done);
        z.avail_out = static_cast<uInt>(room);
        const int code = inflate(&z, Z_NO_FLUSH);
        const size_t made = room - z.avail_out;
        done += made;
        produced_ += static_cast<int64_t>(made);
        if (code == Z_STREAM_END) {
            finished_ = !startNextMember();
        } else if (code == Z_BUF_ERROR) {
            // No progress was possible: with no input left the data stops
            // before the end marker (a truncated file).
            if (z.avail_in == 0 && sourceEnded_) finished_ = true;
        } else if (code != Z_OK) {
            fail(code);
        }
    }
    return done;
}

void InflateStream::rewind() {
    source_->rewind();
    const int code = inflateReset(&zlib_->z);
    if (code != Z_OK) fail(code);
    zlib_->z.avail_in = 0;
    produced_ = 0;
    sourceEnded_ = false;
    finished_ = false;
}

void InflateStream::fail(int code) const {
    const char* message = zlib_->z.msg ? zlib_->z.msg : zError(code);
    if (code == Z_MEM_ERROR) throw VolumeError(name_ + ": out of memory for decompression");
    throw VolumeError(name_ + ": corrupt compressed data after " + std::to_string(produced_) +
                      " decompressed bytes: zlib says '" + message +
                      "' (the file is damaged, or is not gzip/zlib data)");
}

}  // namespace mcvr
