#pragma once
// The cloud cache's counters: jobs by state and outcome, clouds built,
// cache entries that failed their checks, the bytes the clouds hold against
// the disk budget, evictions, builds refused by a limit, and the volumes
// held in memory for builds.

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
    std::atomic<uint64_t> jobsRejected{0};         ///< refused because the queue was full
    std::atomic<uint64_t> cloudsBuilt{0};          ///< preprocessing runs that wrote a cloud
    std::atomic<uint64_t> cacheCorrupt{0};         ///< cache entries that failed their checks
    std::atomic<uint64_t> cacheBytes{0};           ///< clouds in CACHE/clouds at the last count
    std::atomic<uint64_t> cacheBudgetBytes{0};     ///< --cache-max-gb; 0 for none
    std::atomic<uint64_t> evictions{0};            ///< clouds removed to make room
    std::atomic<uint64_t> refusedBudget{0};        ///< builds that did not fit the budget
    std::atomic<uint64_t> refusedCloudLimit{0};    ///< builds past --max-clouds-per-volume
    std::atomic<uint64_t> volumeMemoryBytes{0};    ///< volumes' values held in memory
    std::atomic<uint64_t> volumeMemoryBudget{0};   ///< --volume-memory-mb, in bytes
    std::atomic<uint64_t> volumeMemoryVolumes{0};  ///< volumes held
    std::atomic<uint64_t> volumeMemoryReads{0};    ///< volumes read into memory
    std::atomic<uint64_t> volumeMemoryHits{0};     ///< build passes that read a held volume

    /// The mcvr_cloud* metrics in the Prometheus text format, appended to `out`.
    void text(std::string& out) const;
};

}  // namespace mcvr::server
