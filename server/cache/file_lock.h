#pragma once
// An advisory lock on a file (flock): the single-flight lock that lets
// several server replicas share one cloud cache folder without ever
// building the same cloud twice, and the shared hold that keeps a cloud in
// use from being evicted. The lock belongs to the open file, so it is
// released when the holder closes it or dies, and two holders in one process
// exclude each other as two processes do.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <utility>

namespace mcvr::server {

class FileLock {
  public:
    /// Takes the lock on `path` (created if missing) without waiting;
    /// nullopt when another holder has it. Throws Error when the file
    /// cannot be opened.
    static std::optional<FileLock> tryLock(const std::filesystem::path& path);
    /// Takes a shared hold of the lock on `path` without waiting: readers
    /// of a cloud hold it together, and an exclusive holder (a build, an
    /// eviction) excludes them. nullopt while an exclusive holder has it.
    static std::optional<FileLock> tryShare(const std::filesystem::path& path);
    /// Waits for the lock, trying every `poll`, until it is taken or `stop`
    /// is set (then nullopt).
    static std::optional<FileLock> lock(
        const std::filesystem::path& path, const std::atomic<bool>& stop,
        std::chrono::milliseconds poll = std::chrono::milliseconds(50));

    FileLock(FileLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
    FileLock& operator=(FileLock&& other) noexcept;
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;
    ~FileLock();

  private:
    explicit FileLock(int fd) : fd_(fd) {}
    static std::optional<FileLock> tryFlock(const std::filesystem::path& path, int operation);
    int fd_ = -1;
};

}  // namespace mcvr::server
