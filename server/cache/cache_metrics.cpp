#include "server/cache/cache_metrics.h"

#include "server/net/metrics_text.h"

namespace mcvr::server {

void CacheMetrics::text(std::string& out) const {
    metricHeader(out, "mcvr_cloud_jobs", "gauge", "Cloud jobs by state: queued or running.");
    metricSample(out, "mcvr_cloud_jobs{state=\"queued\"}", jobsQueued.load());
    metricSample(out, "mcvr_cloud_jobs{state=\"running\"}", jobsRunning.load());
    metricHeader(
        out, "mcvr_cloud_jobs_total", "counter",
        "Cloud jobs by outcome: started (one per single-flight key), done, failed, rejected.");
    metricSample(out, "mcvr_cloud_jobs_total{outcome=\"started\"}", jobsStarted.load());
    metricSample(out, "mcvr_cloud_jobs_total{outcome=\"done\"}", jobsDone.load());
    metricSample(out, "mcvr_cloud_jobs_total{outcome=\"failed\"}", jobsFailed.load());
    metricSample(out, "mcvr_cloud_jobs_total{outcome=\"rejected\"}", jobsRejected.load());
    metricHeader(out, "mcvr_clouds_built_total", "counter",
                 "Preprocessing runs that wrote a cloud.");
    metricSample(out, "mcvr_clouds_built_total", cloudsBuilt.load());
    metricHeader(out, "mcvr_cloud_cache_corrupt_total", "counter",
                 "Cache entries that failed their checksums and were set aside.");
    metricSample(out, "mcvr_cloud_cache_corrupt_total", cacheCorrupt.load());
    metricHeader(out, "mcvr_cloud_cache_bytes", "gauge",
                 "Bytes of the clouds the server built (CACHE/clouds), at the last count.");
    metricSample(out, "mcvr_cloud_cache_bytes", cacheBytes.load());
    metricHeader(out, "mcvr_cloud_cache_budget_bytes", "gauge",
                 "The disk budget of those clouds (--cache-max-gb); 0 for none.");
    metricSample(out, "mcvr_cloud_cache_budget_bytes", cacheBudgetBytes.load());
    metricHeader(out, "mcvr_cloud_evictions_total", "counter",
                 "Clouds removed, least recently used first, to make room within the budget.");
    metricSample(out, "mcvr_cloud_evictions_total", evictions.load());
    metricHeader(out, "mcvr_cloud_builds_refused_total", "counter",
                 "Cloud builds refused by a limit: budget (cache_full), clouds_per_volume.");
    metricSample(out, "mcvr_cloud_builds_refused_total{limit=\"budget\"}", refusedBudget.load());
    metricSample(out, "mcvr_cloud_builds_refused_total{limit=\"clouds_per_volume\"}",
                 refusedCloudLimit.load());
    metricHeader(out, "mcvr_volume_memory_bytes", "gauge",
                 "Bytes of volume values held in memory for builds, and their budget "
                 "(--volume-memory-mb).");
    metricSample(out, "mcvr_volume_memory_bytes{kind=\"held\"}", volumeMemoryBytes.load());
    metricSample(out, "mcvr_volume_memory_bytes{kind=\"budget\"}", volumeMemoryBudget.load());
    metricHeader(out, "mcvr_volume_memory_volumes", "gauge", "Volumes held in memory.");
    metricSample(out, "mcvr_volume_memory_volumes", volumeMemoryVolumes.load());
    metricHeader(out, "mcvr_volume_memory_total", "counter",
                 "Volumes read into memory (read), and build passes that read a held one (hit).");
    metricSample(out, "mcvr_volume_memory_total{event=\"read\"}", volumeMemoryReads.load());
    metricSample(out, "mcvr_volume_memory_total{event=\"hit\"}", volumeMemoryHits.load());
}

}  // namespace mcvr::server
