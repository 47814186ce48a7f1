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
    metric(out, "mcvr_stream_sessions_open", "gauge", "WebSocket stream connections open now.",
           sessionsOpen.load());
    metric(out, "mcvr_stream_queued_bytes", "gauge",
           "Frame bytes read for streams and not yet written.", queuedBytes.load());
    metric(out, "mcvr_stream_queued_bytes_peak", "gauge",
           "The most frame bytes queued at once since the start.", queuedBytesPeak.load());
    metric(out, "mcvr_stream_unacked_frames_peak", "gauge",
           "The most frames one stream had unacknowledged at once since the start.",
           unackedFramesPeak.load());
    metric(out, "mcvr_streams_total", "counter", "Stream requests that reached their cloud.",
           started.load());
    metric(out, "mcvr_stream_frames_total", "counter", "Chunk frames written.", frames.load());
    metric(out, "mcvr_stream_chunks_total", "counter", "Cloud chunks written in frames.",
           chunks.load());
    metric(out, "mcvr_stream_samples_total", "counter", "Samples written in frames.",
           samples.load());
    metric(out, "mcvr_stream_bytes_sent_total", "counter", "Frame bytes written, headers included.",
           bytes.load());
    std::lock_guard lock(mutex_);
    labelledCounter(out, "mcvr_streams_done_total", "Streams ended, by done reason.", "reason",
                    done_);
    labelledCounter(out, "mcvr_stream_errors_total", "Error messages sent on streams, by code.",
                    "code", errors_);
}

}  // namespace mcvr::server
