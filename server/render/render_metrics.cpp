#include "server/render/render_metrics.h"

#include "server/net/metrics_text.h"

namespace mcvr::server {

void RenderMetrics::text(std::string& out) const {
    metricHeader(out, "mcvr_renders_total", "counter",
                 "Image requests by outcome: rendered, cache_hit, not_modified, rejected (queue "
                 "full), deadline.");
    metricSample(out, "mcvr_renders_total{outcome=\"rendered\"}", rendersDone.load());
    metricSample(out, "mcvr_renders_total{outcome=\"cache_hit\"}", renderCacheHits.load());
    metricSample(out, "mcvr_renders_total{outcome=\"not_modified\"}", renderNotModified.load());
    metricSample(out, "mcvr_renders_total{outcome=\"rejected\"}", renderQueueRejected.load());
    metricSample(out, "mcvr_renders_total{outcome=\"deadline\"}", renderDeadline.load());
    metricHeader(out, "mcvr_renders", "gauge",
                 "Image renders now: queued for a worker, or running in a render slot.");
    metricSample(out, "mcvr_renders{state=\"queued\"}", rendersQueued.load());
    metricSample(out, "mcvr_renders{state=\"running\"}", rendersRunning.load());
    metricHeader(out, "mcvr_render_build_waits_total", "counter",
                 "Image requests that waited for their cloud to be built before rendering.");
    metricSample(out, "mcvr_render_build_waits_total", renderBuildWaits.load());
    metricHeader(out, "mcvr_render_seconds", "summary",
                 "Time renders took, from a slot to the encoded image.");
    out +=
        "mcvr_render_seconds_sum " + metricNumber(double(renderMicroseconds.load()) * 1e-6) + "\n";
    metricSample(out, "mcvr_render_seconds_count", rendersDone.load());
}

}  // namespace mcvr::server
