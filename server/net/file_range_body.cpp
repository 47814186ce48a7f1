#include "server/net/file_range_body.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/util/error.h"

namespace mcvr::server {

OpenFile::OpenFile(const std::filesystem::path& path)
    : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
    if (fd_ < 0) throw Error(path.string() + ": cannot open: " + std::strerror(errno));
}

OpenFile& OpenFile::operator=(OpenFile&& other) noexcept {
    if (this != &other) {
        if (fd_ >= 0) ::close(fd_);
        fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
}

OpenFile::~OpenFile() {
    if (fd_ >= 0) ::close(fd_);
}

uint64_t OpenFile::size() const {
    struct stat st {};
    return ::fstat(fd_, &st) == 0 ? uint64_t(st.st_size) : 0;
}

boost::optional<std::pair<FileRangeBody::writer::const_buffers_type, bool>>
FileRangeBody::writer::get(boost::beast::error_code& ec) {
    ec = {};
    if (remaining_ == 0) return boost::none;
    const size_t want = size_t(std::min<uint64_t>(remaining_, sizeof buffer_));
    ssize_t got;
    do {
        got = ::pread(body_.file.fd(), buffer_, want, off_t(position_));
    } while (got < 0 && errno == EINTR);
    if (got < 0) {
        ec = boost::beast::error_code(errno, boost::system::system_category());
        return boost::none;
    }
    if (got == 0) {
        // The file shrank under us: the promised Content-Length cannot be met.
        ec = boost::beast::error_code(EIO, boost::system::system_category());
        return boost::none;
    }
    position_ += uint64_t(got);
    remaining_ -= uint64_t(got);
    return std::make_pair(const_buffers_type(buffer_, size_t(got)), remaining_ > 0);
}

}  // namespace mcvr::server
