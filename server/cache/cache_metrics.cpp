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
}

}  // namespace mcvr::server
