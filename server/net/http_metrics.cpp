#include "server/net/http_metrics.h"

#include "server/net/metrics_text.h"

namespace mcvr::server {

void HttpMetrics::connectionClosed(std::string_view reason) {
    std::lock_guard lock(mutex_);
    ++closed_[std::string(reason)];
}

void HttpMetrics::request(std::string_view route, int status, double seconds) {
    std::lock_guard lock(mutex_);
    ++requests_[{std::string(route), status}];
    size_t b = 0;
    while (b < kLatencyBounds.size() && seconds > kLatencyBounds[b]) ++b;
    ++buckets_[b];
    latencySum_ += seconds;
    ++latencyCount_;
}

void HttpMetrics::text(std::string& out) const {
    metric(out, "mcvr_http_connections_open", "gauge", "Connections open now.",
           connectionsOpen.load());
    metric(out, "mcvr_http_connections_total", "counter", "Connections accepted.",
           connectionsTotal.load());
    metric(out, "mcvr_http_bytes_sent_total", "counter", "Response bytes written to sockets.",
           bytesSent.load());
    labelledCounter(out, "mcvr_http_share_exceeded_total",
                    "Connections moved to the reserve or refused, and requests refused, by the "
                    "share they exceeded.",
                    "share",
                    {{"server_connections", overServerConnections.load()},
                     {"client_connections", overClientConnections.load()},
                     {"client_requests", overClientRequests.load()}});
    metric(out, "mcvr_http_reserve_connections_open", "gauge",
           "Connections in the reserve that may ask only /healthz and /metrics.",
           reserveOpen.load());
    metric(out, "mcvr_http_clients_tracked", "gauge",
           "Clients (addresses) the per-client shares remember.", clientsTracked.load());

    std::lock_guard lock(mutex_);
    labelledCounter(out, "mcvr_http_connections_closed_total", "Connections closed, by reason.",
                    "reason", closed_);
    metricHeader(out, "mcvr_http_requests_total", "counter",
                 "Requests answered, by route and status.");
    for (const auto& [key, n] : requests_)
        metricSample(out,
                     "mcvr_http_requests_total{route=\"" + metricLabel(key.first) + "\",status=\"" +
                         std::to_string(key.second) + "\"}",
                     n);
    metricHeader(out, "mcvr_http_request_duration_seconds", "histogram",
                 "Time from a whole request read to its response written.");
    uint64_t cumulative = 0;
    for (size_t b = 0; b <= kLatencyBounds.size(); ++b) {
        cumulative += buckets_[b];
        const std::string le = b < kLatencyBounds.size() ? metricNumber(kLatencyBounds[b]) : "+Inf";
        metricSample(out, "mcvr_http_request_duration_seconds_bucket{le=\"" + le + "\"}",
                     cumulative);
    }
    out += "mcvr_http_request_duration_seconds_sum " + metricNumber(latencySum_) + "\n";
    metricSample(out, "mcvr_http_request_duration_seconds_count", latencyCount_);
}

}  // namespace mcvr::server
