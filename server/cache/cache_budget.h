#pragma once
// The disk budget of the clouds the server builds (CACHE/clouds): what they
// hold, when each was last used, and the eviction of the least recently
// used ones to make room. A cloud's last use is its file's access time,
// which uses set explicitly (touch), so the order survives restarts and is
// shared by replicas on one folder. A cloud in use is never evicted: its
// readers hold its lock file shared (FileLock::tryShare) and an eviction
// takes it exclusively, so a reader in any replica keeps its file; one that
// has opened it keeps reading its inode after the name is gone.
//
// Not thread-safe: the cloud cache calls it under its own mutex.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "server/cache/cache_metrics.h"
#include "server/catalogue/file_stamp.h"
#include "server/net/server_log.h"

namespace mcvr::server {

/// One cloud in CACHE/clouds.
struct CachedCloud {
    std::string hash;        ///< its content hash, the file's name
    std::string volumeHash;  ///< of the volume it was drawn from; empty if unreadable
    uint64_t bytes = 0;
    int64_t lastUseNs = 0;  ///< the later of its access and modification times
};

/// The bytes a build of the cloud `identity` describes is reserved: its
/// size plain-coded (a set-coded cloud is smaller at the precisions
/// requests use), each chunk's framing and its header.
uint64_t estimatedCloudBytes(const CloudHeader& identity);

class CacheBudget {
  public:
    /// `maxBytes` 0: no budget.
    CacheBudget(std::filesystem::path cacheDir, uint64_t maxBytes, CacheMetrics& metrics,
                ServerLog& log);

    uint64_t maxBytes() const { return maxBytes_; }

    /// The clouds in CACHE/clouds now (each header is read once per file stamp).
    std::vector<CachedCloud> scan();
    /// Evicts the least recently used of `clouds` (a scan) that no one
    /// uses until they and `needed` more bytes fit the budget; whether they do.
    bool makeRoom(std::vector<CachedCloud> clouds, uint64_t needed);
    /// Records a use of the cloud `hash` (a stream, a download, a render):
    /// its file's access time becomes now, at most every few seconds.
    void touch(const std::string& hash);

  private:
    struct Known {
        FileStamp stamp;
        std::string volumeHash;
    };
    bool evict(const CachedCloud& cloud);

    std::filesystem::path cloudsDir_;
    std::filesystem::path locksDir_;
    uint64_t maxBytes_;
    CacheMetrics& metrics_;
    ServerLog& log_;
    std::map<std::string, Known> known_;  ///< by hash
    std::map<std::string, std::chrono::steady_clock::time_point> touched_;
};

}  // namespace mcvr::server
