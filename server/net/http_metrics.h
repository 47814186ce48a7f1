#pragma once
// The transport's counters: connections open and closed (by reason), bytes
// written, and requests by route and status with a latency histogram.
// Atomics or behind one mutex, so every session updates them freely.

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

namespace mcvr::server {

class HttpMetrics {
  public:
    /// Upper bounds (seconds) of the latency histogram's buckets, +Inf aside.
    static constexpr std::array<double, 10> kLatencyBounds = {0.0005, 0.001, 0.0025, 0.005, 0.01,
                                                              0.025,  0.05,  0.1,    0.5,   2.5};

    std::atomic<int64_t> connectionsOpen{0};
    std::atomic<uint64_t> connectionsTotal{0};
    std::atomic<uint64_t> bytesSent{0};
    /// The per-client shares (ClientShares): connections moved to the
    /// reserve or refused because the server's limit or the client's share
    /// was reached, and requests refused by the client's rate (429).
    std::atomic<uint64_t> overServerConnections{0}, overClientConnections{0}, overClientRequests{0};
    std::atomic<int64_t> reserveOpen{0};     ///< connections in the reserve now
    std::atomic<int64_t> clientsTracked{0};  ///< clients the shares remember now

    /// One closed connection and why: "client", "timeout", "limit", "error", "shutdown".
    void connectionClosed(std::string_view reason);
    /// One answered request: its route pattern ("/api/v1/volumes/{name}"), status, duration.
    void request(std::string_view route, int status, double seconds);

    /// The mcvr_http_* metrics in the Prometheus text format, appended to `out`.
    void text(std::string& out) const;

  private:
    mutable std::mutex mutex_;
    std::map<std::string, uint64_t> closed_;
    std::map<std::pair<std::string, int>, uint64_t> requests_;
    std::array<uint64_t, kLatencyBounds.size() + 1> buckets_{};  ///< not cumulative
    double latencySum_ = 0.0;
    uint64_t latencyCount_ = 0;
};

}  // namespace mcvr::server
