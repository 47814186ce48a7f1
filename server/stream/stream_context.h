#pragma once
// What every cloud stream of a server shares: the transport's context (its
// limits, log, counters and session registry), the stream limits and
// counters, the cloud cache the streams read from, the largest cloud a
// stream may ask to be built, and the previews of residual clouds.

#include <cstdint>

#include "server/cache/cloud_cache.h"
#include "server/net/http_context.h"
#include "server/stream/preview_cache.h"
#include "server/stream/stream_limits.h"
#include "server/stream/stream_metrics.h"

namespace mcvr::server {

struct StreamContext {
    HttpContext& http;
    const StreamLimits& limits;
    StreamMetrics& metrics;
    CloudCache& clouds;
    uint64_t maxSamples;
    PreviewCache previews{};
};

}  // namespace mcvr::server
