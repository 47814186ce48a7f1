#include "server/http/server_metrics.h"

#include <cstdio>

namespace mcvr::http {
namespace {

void metric(std::string& out, const char* name, const char* type, const char* help) {
    out += "# HELP " + std::string(name) + " " + help + "\n";
    out += "# TYPE " + std::string(name) + " " + type + "\n";
}

template <typename T>
void sample(std::string& out, const std::string& name, T value) {
    out += name + " " + std::to_string(value) + "\n";
}

// Label values are route patterns and reasons the server chose, but are
// escaped anyway as the format asks (backslash, quote, newline).
std::string label(std::string_view value) {
    std::string s;
    for (char c : value) {
        if (c == '\\' || c == '"') s += '\\';
        if (c == '\n') {
            s += "\\n";
            continue;
        }
        s += c;
    }
    return s;
}

// A counter with one label, one sample per value seen.
void labelled(std::string& out, const char* name, const char* help, const char* key,
              const std::map<std::string, uint64_t>& values) {
    metric(out, name, "counter", help);
    for (const auto& [value, n] : values)
        sample(out, std::string(name) + "{" + key + "=\"" + label(value) + "\"}", n);
}

std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", v);
    return text;
}

}  // namespace

void ServerMetrics::connectionClosed(std::string_view reason) {
    std::lock_guard lock(mutex_);
    ++closed_[std::string(reason)];
}

void ServerMetrics::request(std::string_view route, int status, double seconds) {
    std::lock_guard lock(mutex_);
    ++requests_[{std::string(route), status}];
    size_t b = 0;
    while (b < kLatencyBounds.size() && seconds > kLatencyBounds[b]) ++b;
    ++buckets_[b];
    latencySum_ += seconds;
    ++latencyCount_;
}

void ServerMetrics::streamDone(std::string_view reason) {
    std::lock_guard lock(mutex_);
    ++streamsDone_[std::string(reason)];
}

void ServerMetrics::streamError(std::string_view code) {
    std::lock_guard lock(mutex_);
    ++streamErrors_[std::string(code)];
}

namespace {

template <typename T>
void raiseTo(std::atomic<T>& peak, T value) {
    T seen = peak.load();
    while (value > seen && !peak.compare_exchange_weak(seen, value)) {
    }
}

}  // namespace

void ServerMetrics::streamQueued(int64_t delta) {
    raiseTo(streamQueuedBytesPeak, streamQueuedBytes += delta);
}

void ServerMetrics::streamUnacked(uint64_t frames) {
    raiseTo(streamUnackedFramesPeak, frames);
}

void ServerMetrics::streamText(std::string& out) const {
    metric(out, "mcvr_stream_sessions_open", "gauge", "WebSocket stream connections open now.");
    sample(out, "mcvr_stream_sessions_open", streamSessionsOpen.load());
    const struct {
        const char* name;
        const char* help;
        int64_t value;
    } gauges[] = {
        {"mcvr_stream_queued_bytes", "Frame bytes read for streams and not yet written.",
         streamQueuedBytes.load()},
        {"mcvr_stream_queued_bytes_peak", "The most frame bytes queued at once since the start.",
         streamQueuedBytesPeak.load()},
        {"mcvr_stream_unacked_frames_peak",
         "The most frames one stream had unacknowledged at once since the start.",
         int64_t(streamUnackedFramesPeak.load())},
    };
    for (const auto& g : gauges) {
        metric(out, g.name, "gauge", g.help);
        sample(out, g.name, g.value);
    }
    const struct {
        const char* name;
        const char* help;
        uint64_t value;
    } counters[] = {
        {"mcvr_streams_total", "Stream requests that reached their cloud.", streamsStarted},
        {"mcvr_stream_frames_total", "Chunk frames written.", streamFrames},
        {"mcvr_stream_chunks_total", "Cloud chunks written in frames.", streamChunks},
        {"mcvr_stream_samples_total", "Samples written in frames.", streamSamples},
        {"mcvr_stream_bytes_sent_total", "Frame bytes written, headers included.", streamBytes},
    };
    for (const auto& c : counters) {
        metric(out, c.name, "counter", c.help);
        sample(out, c.name, c.value);
    }
    labelled(out, "mcvr_streams_done_total", "Streams ended, by done reason.", "reason",
             streamsDone_);
    labelled(out, "mcvr_stream_errors_total", "Error messages sent on streams, by code.", "code",
             streamErrors_);
}

std::string ServerMetrics::text() const {
    std::string out;
    metric(out, "mcvr_http_connections_open", "gauge", "Connections open now.");
    sample(out, "mcvr_http_connections_open", connectionsOpen.load());
    metric(out, "mcvr_http_connections_total", "counter", "Connections accepted.");
    sample(out, "mcvr_http_connections_total", connectionsTotal.load());
    metric(out, "mcvr_http_bytes_sent_total", "counter", "Response bytes written to sockets.");
    sample(out, "mcvr_http_bytes_sent_total", bytesSent.load());

    std::lock_guard lock(mutex_);
    labelled(out, "mcvr_http_connections_closed_total", "Connections closed, by reason.", "reason",
             closed_);
    metric(out, "mcvr_http_requests_total", "counter", "Requests answered, by route and status.");
    for (const auto& [key, n] : requests_)
        sample(out,
               "mcvr_http_requests_total{route=\"" + label(key.first) + "\",status=\"" +
                   std::to_string(key.second) + "\"}",
               n);
    metric(out, "mcvr_http_request_duration_seconds", "histogram",
           "Time from a whole request read to its response written.");
    uint64_t cumulative = 0;
    for (size_t b = 0; b <= kLatencyBounds.size(); ++b) {
        cumulative += buckets_[b];
        const std::string le = b < kLatencyBounds.size() ? number(kLatencyBounds[b]) : "+Inf";
        sample(out, "mcvr_http_request_duration_seconds_bucket{le=\"" + le + "\"}", cumulative);
    }
    out += "mcvr_http_request_duration_seconds_sum " + number(latencySum_) + "\n";
    sample(out, "mcvr_http_request_duration_seconds_count", latencyCount_);

    metric(out, "mcvr_cloud_jobs", "gauge", "Cloud jobs by state: queued or running.");
    sample(out, "mcvr_cloud_jobs{state=\"queued\"}", jobsQueued.load());
    sample(out, "mcvr_cloud_jobs{state=\"running\"}", jobsRunning.load());
    metric(out, "mcvr_cloud_jobs_total", "counter",
           "Cloud jobs by outcome: started (one per single-flight key), done, failed, rejected.");
    sample(out, "mcvr_cloud_jobs_total{outcome=\"started\"}", jobsStarted.load());
    sample(out, "mcvr_cloud_jobs_total{outcome=\"done\"}", jobsDone.load());
    sample(out, "mcvr_cloud_jobs_total{outcome=\"failed\"}", jobsFailed.load());
    sample(out, "mcvr_cloud_jobs_total{outcome=\"rejected\"}", jobsRejected.load());
    metric(out, "mcvr_clouds_built_total", "counter", "Preprocessing runs that wrote a cloud.");
    sample(out, "mcvr_clouds_built_total", cloudsBuilt.load());
    metric(out, "mcvr_cloud_cache_corrupt_total", "counter",
           "Cache entries that failed their checksums and were set aside.");
    sample(out, "mcvr_cloud_cache_corrupt_total", cacheCorrupt.load());
    metric(out, "mcvr_renders_total", "counter",
           "Image requests by outcome: rendered, cache_hit, not_modified, rejected (queue "
           "full), deadline.");
    sample(out, "mcvr_renders_total{outcome=\"rendered\"}", rendersDone.load());
    sample(out, "mcvr_renders_total{outcome=\"cache_hit\"}", renderCacheHits.load());
    sample(out, "mcvr_renders_total{outcome=\"not_modified\"}", renderNotModified.load());
    sample(out, "mcvr_renders_total{outcome=\"rejected\"}", renderQueueRejected.load());
    sample(out, "mcvr_renders_total{outcome=\"deadline\"}", renderDeadline.load());
    metric(out, "mcvr_renders", "gauge",
           "Image renders now: queued for a worker, or running in a render slot.");
    sample(out, "mcvr_renders{state=\"queued\"}", rendersQueued.load());
    sample(out, "mcvr_renders{state=\"running\"}", rendersRunning.load());
    metric(out, "mcvr_render_seconds", "summary",
           "Time renders took, from a slot to the encoded image.");
    out += "mcvr_render_seconds_sum " + number(double(renderMicroseconds.load()) * 1e-6) + "\n";
    sample(out, "mcvr_render_seconds_count", rendersDone.load());
    streamText(out);
    return out;
}

}  // namespace mcvr::http
