#include "core/cloud/cloud_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/coarse_section.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "core/util/interrupt_cleanup.h"
#include "core/util/nested_json.h"
#include "core/util/parallel.h"

namespace mcvr {
namespace {

void writeBytes(std::ostream& out, std::span<const uint8_t> bytes, const std::string& what) {
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out)
        throw CloudError("cannot write the point cloud: the output failed while writing " + what);
}

// An output buffer over a POSIX file descriptor. Unlike std::filebuf it keeps
// the errno of a failed write, so that "No space left on device" reaches the
// user instead of a bare stream failure.
class FdOutBuf final : public std::streambuf {
  public:
    explicit FdOutBuf(int fd) : fd_(fd) { setp(buffer_.data(), buffer_.data() + buffer_.size()); }

    /// errno of the first failed write; 0 while every write succeeded.
    int error() const { return error_; }

  protected:
    int_type overflow(int_type ch) override {
        if (!flushBuffer()) return traits_type::eof();
        if (!traits_type::eq_int_type(ch, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(ch);
            pbump(1);
        }
        return traits_type::not_eof(ch);
    }

    // Chunks are large: write them straight through rather than copy them.
    std::streamsize xsputn(const char* s, std::streamsize n) override {
        if (n < std::streamsize(buffer_.size())) return std::streambuf::xsputn(s, n);
        if (!flushBuffer() || !writeAll(s, size_t(n))) return 0;
        return n;
    }

    int sync() override { return flushBuffer() ? 0 : -1; }

  private:
    bool writeAll(const char* p, size_t n) {
        while (n > 0 && error_ == 0) {
            const ssize_t w = ::write(fd_, p, n);
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) {
                error_ = w < 0 ? errno : EIO;
                break;
            }
            p += w;
            n -= size_t(w);
        }
        return error_ == 0;
    }

    bool flushBuffer() {
        const bool ok = writeAll(pbase(), size_t(pptr() - pbase()));
        setp(buffer_.data(), buffer_.data() + buffer_.size());
        return ok;
    }

    int fd_;
    int error_ = 0;
    std::array<char, 1 << 16> buffer_;
};

// A file created next to its target and renamed onto it by commit(); until
// then the destructor closes and removes it.
class TemporaryFile {
  public:
    explicit TemporaryFile(const std::filesystem::path& target) : target_(target) {
        std::random_device random;
        for (int attempt = 0; attempt < 16; ++attempt) {
            char suffix[16];
            std::snprintf(suffix, sizeof suffix, ".tmp-%08x", unsigned(random()));
            path_ = target;
            path_ += suffix;
            fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
            if (fd_ >= 0) {
                cleanup_.emplace(path_);
                return;
            }
            if (errno != EEXIST) break;
        }
        const int error = errno;
        fail(error, "cannot create the temporary file " + path_.string());
    }

    ~TemporaryFile() {
        if (fd_ >= 0) ::close(fd_);
        if (!committed_) ::unlink(path_.c_str());
    }

    TemporaryFile(const TemporaryFile&) = delete;
    TemporaryFile& operator=(const TemporaryFile&) = delete;

    int fd() const { return fd_; }

    // fsync before rename: otherwise a crash soon after could leave the new
    // name pointing at a file whose data never reached the disk.
    void commit() {
        if (::fsync(fd_) != 0) fail(errno, "cannot flush it to disk");
        const int fd = fd_;
        fd_ = -1;
        if (::close(fd) != 0) fail(errno, "cannot close it");
        if (std::rename(path_.c_str(), target_.c_str()) != 0)
            fail(errno, "cannot rename the temporary file onto it");
        committed_ = true;
        cleanup_.reset();
        syncDirectory();
    }

  private:
    // `error` is errno as the failed call left it, read before any other call.
    [[noreturn]] void fail(int error, std::string_view what) const {
        throw CloudError("cannot save point cloud " + target_.string() + ": " + std::string(what) +
                         ": " + std::strerror(error));
    }

    // Makes the rename itself durable; best effort, the file is complete already.
    void syncDirectory() const {
        const std::filesystem::path dir = target_.has_parent_path() ? target_.parent_path() : ".";
        const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (fd < 0) return;
        ::fsync(fd);
        ::close(fd);
    }

    std::filesystem::path target_;
    std::filesystem::path path_;
    int fd_ = -1;
    bool committed_ = false;
    std::optional<InterruptCleanup> cleanup_;
};

}  // namespace

std::vector<uint8_t> encodeFileHeader(const CloudHeader& header) {
    // A volume name taken from a file name may be any bytes; JSON needs
    // UTF-8, so invalid sequences are written as U+FFFD.
    const std::string text =
        nlohmann::json(header).dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
    try {
        (void)parseNestedJson(text, kMaxHeaderJsonDepth).get<CloudHeader>();
    } catch (const Error& e) {
        throw CloudError(std::string("cannot write a point cloud with an invalid header: ") +
                         e.what());
    }
    if (text.size() > kMaxHeaderJsonBytes)
        throw CloudError("cannot write a point cloud whose header JSON is " +
                         std::to_string(text.size()) + " bytes: the format allows at most " +
                         std::to_string(kMaxHeaderJsonBytes) + "; remove extra header fields");
    const auto* json = reinterpret_cast<const uint8_t*>(text.data());
    std::vector<uint8_t> out(kFileHeaderPrefixBytes + text.size() + kCrcBytes);
    std::memcpy(out.data(), kCloudMagic.data(), kCloudMagic.size());
    storeLE32(&out[8], uint32_t(header.formatVersion));
    storeLE32(&out[12], uint32_t(text.size()));
    std::memcpy(&out[kFileHeaderPrefixBytes], json, text.size());
    storeLE32(&out[kFileHeaderPrefixBytes + text.size()], crc32c({json, text.size()}));
    return out;
}

void writeCloud(std::ostream& out, const PointCloud& cloud, const CloudProgress& progress,
                const CoarseGrid* coarse) {
    const CloudHeader& header = cloud.header();
    if (header.residual.has_value() != (coarse != nullptr))
        throw CloudError(header.residual ? "cannot write a residual cloud without its coarse grid"
                                         : "cannot write a coarse grid with a plain cloud");
    writeBytes(out, encodeFileHeader(header), "the header");
    if (coarse) writeBytes(out, encodeCoarseSection(header, *coarse), "the coarse grid");
    // Chunks are encoded a batch at a time on every worker (a set-coded
    // chunk costs a sort of its codes) and written in order.
    const uint64_t chunks = chunkCount(header);
    const uint64_t batch = 4 * uint64_t(workerCount());
    std::vector<std::vector<uint8_t>> encoded;
    uint64_t done = 0;
    for (uint64_t c0 = 0; c0 < chunks; c0 += batch) {
        encoded.assign(size_t(std::min(batch, chunks - c0)), {});
        parallelFor(0, int64_t(encoded.size()), 1, [&](int, int64_t b, int64_t e) {
            for (int64_t i = b; i < e; ++i) {
                const uint64_t c = c0 + uint64_t(i);
                encoded[size_t(i)] = encodeChunk(header, cloud, firstSampleOfChunk(header, c),
                                                 chunkSampleCount(header, c));
            }
        });
        for (size_t i = 0; i < encoded.size(); ++i) {
            writeBytes(out, encoded[i], "chunk " + std::to_string(c0 + i));
            done += chunkSampleCount(header, c0 + i);
            if (progress) progress(done, header.sampleCount);
        }
    }
    out.flush();
    if (!out) throw CloudError("cannot write the point cloud: the output failed at its end");
}

void saveCloud(const std::filesystem::path& path, const PointCloud& cloud,
               const CloudProgress& progress, const CoarseGrid* coarse) {
    TemporaryFile file(path);
    FdOutBuf buffer(file.fd());
    std::ostream out(&buffer);
    try {
        writeCloud(out, cloud, progress, coarse);
    } catch (const CloudError& e) {
        if (buffer.error() != 0)
            throw CloudError("cannot save point cloud " + path.string() +
                             ": writing failed: " + std::strerror(buffer.error()));
        throw CloudError("cannot save point cloud " + path.string() + ": " + e.what());
    }
    file.commit();
}

}  // namespace mcvr
