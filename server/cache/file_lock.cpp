#include "server/cache/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include "core/util/error.h"

namespace mcvr::server {

std::optional<FileLock> FileLock::tryLock(const std::filesystem::path& path) {
    return tryFlock(path, LOCK_EX);
}

std::optional<FileLock> FileLock::tryShare(const std::filesystem::path& path) {
    return tryFlock(path, LOCK_SH);
}

std::optional<FileLock> FileLock::tryFlock(const std::filesystem::path& path, int operation) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
        throw Error(path.string() + ": cannot open the lock file: " + std::strerror(errno) +
                    " (is the cache folder writable?)");
    int rc;
    do {
        rc = ::flock(fd, operation | LOCK_NB);
    } while (rc != 0 && errno == EINTR);
    if (rc == 0) return FileLock(fd);
    const int error = errno;
    ::close(fd);
    if (error == EWOULDBLOCK) return std::nullopt;
    throw Error(path.string() + ": cannot lock: " + std::strerror(error));
}

std::optional<FileLock> FileLock::lock(const std::filesystem::path& path,
                                       const std::atomic<bool>& stop,
                                       std::chrono::milliseconds poll) {
    while (!stop.load()) {
        if (auto held = tryLock(path)) return held;
        std::this_thread::sleep_for(poll);
    }
    return std::nullopt;
}

FileLock& FileLock::operator=(FileLock&& other) noexcept {
    if (this != &other) {
        if (fd_ >= 0) ::close(fd_);
        fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
}

FileLock::~FileLock() {
    // Closing the descriptor releases the lock. The file stays: removing it
    // would let a waiter lock a file that a newcomer has already replaced.
    if (fd_ >= 0) ::close(fd_);
}

}  // namespace mcvr::server
