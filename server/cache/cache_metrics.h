#pragma once
// The cloud cache's counters: jobs by state and outcome, clouds built, and
// cache entries that failed their checks.

#include <atomic>
#include <cstdint>
#include <string>

namespace mcvr::server {

struct CacheMetrics {
    std::atomic<int64_t> jobsQueued{0};
    std::atomic<int64_t> jobsRunning{0};
    std::atomic<uint64_t> jobsStarted{0};  ///< jobs created (one per single-flight key)
    std::atomic<uint64_t> jobsDone{0};
    std::atomic<uint64_t> jobsFailed{0};
    std::atomic<uint64_t> jobsRejected{0};  ///< refused because the queue was full
    std::atomic<uint64_t> cloudsBuilt{0};   ///< preprocessing runs that wrote a cloud
    std::atomic<uint64_t> cacheCorrupt{0};  ///< cache entries that failed their checks

    /// The mcvr_cloud* metrics in the Prometheus text format, appended to `out`.
    void text(std::string& out) const;
};

}  // namespace mcvr::server
