#include "server/stream/stream_metrics.h"

#include "server/net/metrics_text.h"

namespace mcvr::server {

void StreamMetrics::done(std::string_view reason) {
    std::lock_guard lock(mutex_);
    ++done_[std::string(reason)];
}

void StreamMetrics::error(std::string_view code) {
    std::lock_guard lock(mutex_);
    ++errors_[std::string(code)];
}

void StreamMetrics::queued(int64_t delta) {
    raiseTo(queuedBytesPeak, queuedBytes += delta);
}

void StreamMetrics::unacked(uint64_t framesUnacked) {
    raiseTo(unackedFramesPeak, framesUnacked);
}

void StreamMetrics::text(std::string& out) const {
    metricHeader(out, "mcvr_stream_sessions_open", "gauge",
                 "WebSocket stream connections open now.");
    metricSample(out, "mcvr_stream_sessions_open", sessionsOpen.load());
    const struct {
        const char* name;
        const char* help;
        int64_t value;
    } gauges[] = {
        {"mcvr_stream_queued_bytes", "Frame bytes read for streams and not yet written.",
         queuedBytes.load()},
        {"mcvr_stream_queued_bytes_peak", "The most frame bytes queued at once since the start.",
         queuedBytesPeak.load()},
        {"mcvr_stream_unacked_frames_peak",
         "The most frames one stream had unacknowledged at once since the start.",
         int64_t(unackedFramesPeak.load())},
    };
    for (const auto& g : gauges) {
        metricHeader(out, g.name, "gauge", g.help);
        metricSample(out, g.name, g.value);
    }
    const struct {
        const char* name;
        const char* help;
        uint64_t value;
    } counters[] = {
        {"mcvr_streams_total", "Stream requests that reached their cloud.", started},
        {"mcvr_stream_frames_total", "Chunk frames written.", frames},
        {"mcvr_stream_chunks_total", "Cloud chunks written in frames.", chunks},
        {"mcvr_stream_samples_total", "Samples written in frames.", samples},
        {"mcvr_stream_bytes_sent_total", "Frame bytes written, headers included.", bytes},
    };
    for (const auto& c : counters) {
        metricHeader(out, c.name, "counter", c.help);
        metricSample(out, c.name, c.value);
    }
    std::lock_guard lock(mutex_);
    labelledCounter(out, "mcvr_streams_done_total", "Streams ended, by done reason.", "reason",
                    done_);
    labelledCounter(out, "mcvr_stream_errors_total", "Error messages sent on streams, by code.",
                    "code", errors_);
}

}  // namespace mcvr::server
