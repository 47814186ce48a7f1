#include "server/render/render_metrics.h"

#include "server/net/metrics_text.h"

namespace mcvr::server {

void RenderMetrics::text(std::string& out) const {
    labelledMetric(out, "mcvr_renders_total", "counter",
                   "Image requests by outcome: rendered, cache_hit, not_modified, rejected (queue "
                   "full), deadline.",
                   "outcome",
                   {{"rendered", rendersDone.load()},
                    {"cache_hit", renderCacheHits.load()},
                    {"not_modified", renderNotModified.load()},
                    {"rejected", renderQueueRejected.load()},
                    {"deadline", renderDeadline.load()}});
    labelledMetric(
        out, "mcvr_renders", "gauge",
        "Image renders now: queued for a worker, or running in a render slot.", "state",
        {{"queued", uint64_t(rendersQueued.load())}, {"running", uint64_t(rendersRunning.load())}});
    metric(out, "mcvr_render_build_waits_total", "counter",
           "Image requests that waited for their cloud to be built before rendering.",
           renderBuildWaits.load());
    metricHeader(out, "mcvr_render_seconds", "summary",
                 "Time renders took, from a slot to the encoded image.");
    out +=
        "mcvr_render_seconds_sum " + metricNumber(double(renderMicroseconds.load()) * 1e-6) + "\n";
    metricSample(out, "mcvr_render_seconds_count", rendersDone.load());
}

}  // namespace mcvr::server
