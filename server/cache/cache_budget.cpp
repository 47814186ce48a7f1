#include "server/cache/cache_budget.h"

#include <fcntl.h>
#include <sys/stat.h>

#include <algorithm>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/util/error.h"
#include "server/cache/file_lock.h"

namespace mcvr::server {
namespace fs = std::filesystem;

namespace {

// Access times are written at most this often per cloud: the order of
// eviction needs no finer grain, and a busy cloud costs no write per request.
constexpr auto kTouchInterval = std::chrono::seconds(10);

int64_t nanoseconds(const timespec& t) {
    return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

// Room for a cloud's header JSON, which is a few kilobytes.
constexpr uint64_t kHeaderAllowance = 64u << 10;

}  // namespace

uint64_t estimatedCloudBytes(const CloudHeader& identity) {
    const uint64_t chunks = chunkCount(identity);
    return identity.sampleCount * sampleBytes(identity) + chunks * (kChunkPrefixBytes + kCrcBytes) +
           kHeaderAllowance;
}

CacheBudget::CacheBudget(fs::path cacheDir, uint64_t maxBytes, CacheMetrics& metrics,
                         ServerLog& log)
    : cloudsDir_(cacheDir / "clouds"),
      locksDir_(cacheDir / "locks"),
      maxBytes_(maxBytes),
      metrics_(metrics),
      log_(log) {
    metrics_.cacheBudgetBytes = maxBytes_;
}

std::vector<CachedCloud> CacheBudget::scan() {
    std::vector<CachedCloud> clouds;
    std::map<std::string, Known> known;
    uint64_t total = 0;
    std::error_code ec;
    for (fs::directory_iterator it(cloudsDir_, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::path& path = it->path();
        struct stat st {};
        if (path.extension() != ".mcpc" || ::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        CachedCloud c{path.stem().string(), "", uint64_t(st.st_size),
                      std::max(nanoseconds(st.st_atim), nanoseconds(st.st_mtim))};
        const FileStamp stamp{c.bytes, nanoseconds(st.st_mtim)};
        auto old = known_.find(c.hash);
        if (old != known_.end() && old->second.stamp == stamp) {
            c.volumeHash = old->second.volumeHash;
        } else {
            try {
                c.volumeHash = CloudReader(path).header().volumeHash;
            } catch (const Error&) {
                // Unreadable: it counts against the budget, and its check removes it.
            }
        }
        known[c.hash] = {stamp, c.volumeHash};
        total += c.bytes;
        clouds.push_back(std::move(c));
    }
    known_ = std::move(known);
    metrics_.cacheBytes = total;
    return clouds;
}

bool CacheBudget::makeRoom(std::vector<CachedCloud> clouds, uint64_t needed) {
    if (maxBytes_ == 0) return true;
    uint64_t total = 0;
    for (const CachedCloud& c : clouds) total += c.bytes;
    std::sort(clouds.begin(), clouds.end(),
              [](const CachedCloud& a, const CachedCloud& b) { return a.lastUseNs < b.lastUseNs; });
    for (const CachedCloud& c : clouds) {
        if (total + needed <= maxBytes_) break;
        if (evict(c)) total -= c.bytes;
    }
    metrics_.cacheBytes = total;
    return total + needed <= maxBytes_;
}

bool CacheBudget::evict(const CachedCloud& cloud) {
    // Held shared by every reader of the cloud, and exclusively by its build.
    const auto held = FileLock::tryLock(locksDir_ / (cloud.hash + ".lock"));
    if (!held) return false;
    std::error_code ec;
    if (!fs::remove(cloudsDir_ / (cloud.hash + ".mcpc"), ec)) return false;
    known_.erase(cloud.hash);
    touched_.erase(cloud.hash);
    ++metrics_.evictions;
    const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    const double idle = double(now - cloud.lastUseNs) / 1e9;
    log_.event("cloud_evicted",
               {{"hash", cloud.hash}, {"bytes", cloud.bytes}, {"idle_s", std::max(0.0, idle)}});
    return true;
}

void CacheBudget::touch(const std::string& hash) {
    const auto now = std::chrono::steady_clock::now();
    auto [it, added] = touched_.try_emplace(hash, now);
    if (!added && now - it->second < kTouchInterval) return;
    it->second = now;
    const timespec times[2] = {{0, UTIME_NOW}, {0, UTIME_OMIT}};
    // A cloud made ahead is not ours to stamp, and a failure only ages the cloud.
    ::utimensat(AT_FDCWD, (cloudsDir_ / (hash + ".mcpc")).c_str(), times, 0);
}

}  // namespace mcvr::server
