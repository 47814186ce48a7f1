#pragma once
// The image endpoints' counters: image requests by outcome, renders queued
// and running, and the time renders took.

#include <atomic>
#include <cstdint>
#include <string>

namespace mcvr::server {

struct RenderMetrics {
    std::atomic<uint64_t> rendersDone{0};          ///< images rendered
    std::atomic<uint64_t> renderCacheHits{0};      ///< images served from the image cache
    std::atomic<uint64_t> renderNotModified{0};    ///< 304s to If-None-Match
    std::atomic<uint64_t> renderQueueRejected{0};  ///< 503s: the render queue was full
    std::atomic<uint64_t> renderDeadline{0};       ///< 503s: the deadline passed
    std::atomic<uint64_t> renderBuildWaits{0};     ///< image requests that waited for a build
    std::atomic<uint64_t> renderMicroseconds{0};   ///< time spent rendering, summed
    std::atomic<int64_t> rendersQueued{0};         ///< image requests waiting for an image worker
    std::atomic<int64_t> rendersRunning{0};        ///< image renders holding a render slot

    /// The mcvr_render* metrics in the Prometheus text format, appended to `out`.
    void text(std::string& out) const;
};

}  // namespace mcvr::server
