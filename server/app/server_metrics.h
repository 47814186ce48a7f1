#pragma once
// Every room's counters together, as GET /metrics serves them in the
// Prometheus text format: the transport, the cloud cache, the image
// endpoints and the cloud streams, in that order.

#include <string>

#include "server/cache/cache_metrics.h"
#include "server/net/http_metrics.h"
#include "server/render/render_metrics.h"
#include "server/stream/stream_metrics.h"

namespace mcvr::server {

struct ServerMetrics {
    HttpMetrics http;
    CacheMetrics cache;
    RenderMetrics render;
    StreamMetrics stream;

    /// Every metric in the Prometheus text exposition format.
    std::string text() const;
};

}  // namespace mcvr::server
