#include "server/cache/cache_metrics.h"

#include "server/net/metrics_text.h"

namespace mcvr::server {

void CacheMetrics::text(std::string& out) const {
    labelledMetric(
        out, "mcvr_cloud_jobs", "gauge", "Cloud jobs by state: queued or running.", "state",
        {{"queued", uint64_t(jobsQueued.load())}, {"running", uint64_t(jobsRunning.load())}});
    labelledMetric(
        out, "mcvr_cloud_jobs_total", "counter",
        "Cloud jobs by outcome: started (one per single-flight key), done, failed, rejected.",
        "outcome",
        {{"started", jobsStarted.load()},
         {"done", jobsDone.load()},
         {"failed", jobsFailed.load()},
         {"rejected", jobsRejected.load()}});
    metric(out, "mcvr_clouds_built_total", "counter", "Preprocessing runs that wrote a cloud.",
           cloudsBuilt.load());
    metric(out, "mcvr_cloud_cache_corrupt_total", "counter",
           "Cache entries that failed their checksums and were set aside.", cacheCorrupt.load());
    metric(out, "mcvr_cloud_cache_bytes", "gauge",
           "Bytes of the clouds the server built (CACHE/clouds), at the last count.",
           cacheBytes.load());
    metric(out, "mcvr_cloud_cache_budget_bytes", "gauge",
           "The disk budget of those clouds (--cache-max-gb); 0 for none.",
           cacheBudgetBytes.load());
    metric(out, "mcvr_cloud_evictions_total", "counter",
           "Clouds removed, least recently used first, to make room within the budget.",
           evictions.load());
    labelledMetric(
        out, "mcvr_cloud_builds_refused_total", "counter",
        "Cloud builds refused by a limit: budget (cache_full), clouds_per_volume.", "limit",
        {{"budget", refusedBudget.load()}, {"clouds_per_volume", refusedCloudLimit.load()}});
    labelledMetric(out, "mcvr_volume_memory_bytes", "gauge",
                   "Bytes of volume values held in memory for builds, and their budget "
                   "(--volume-memory-mb).",
                   "kind",
                   {{"held", volumeMemoryBytes.load()}, {"budget", volumeMemoryBudget.load()}});
    metric(out, "mcvr_volume_memory_volumes", "gauge", "Volumes held in memory.",
           volumeMemoryVolumes.load());
    labelledMetric(out, "mcvr_volume_memory_total", "counter",
                   "Volumes read into memory (read), and build passes that read a held one (hit).",
                   "event", {{"read", volumeMemoryReads.load()}, {"hit", volumeMemoryHits.load()}});
}

}  // namespace mcvr::server
