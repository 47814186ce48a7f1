#pragma once
// The server's counters, served by GET /metrics in the Prometheus text
// format (version 0.0.4): connections, bytes, requests by route and status,
// a request latency histogram, the cloud jobs and the WebSocket streams. Counters are atomics or
// sit behind one mutex, so sessions and job threads update them freely.

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

namespace mcvr::http {

class ServerMetrics {
  public:
    /// Upper bounds (seconds) of the latency histogram's buckets, +Inf aside.
    static constexpr std::array<double, 10> kLatencyBounds = {0.0005, 0.001, 0.0025, 0.005, 0.01,
                                                              0.025,  0.05,  0.1,    0.5,   2.5};

    std::atomic<int64_t> connectionsOpen{0};
    std::atomic<uint64_t> connectionsTotal{0};
    std::atomic<uint64_t> bytesSent{0};

    std::atomic<int64_t> jobsQueued{0};
    std::atomic<int64_t> jobsRunning{0};
    std::atomic<uint64_t> jobsStarted{0};  ///< jobs created (one per single-flight key)
    std::atomic<uint64_t> jobsDone{0};
    std::atomic<uint64_t> jobsFailed{0};
    std::atomic<uint64_t> jobsRejected{0};  ///< refused because the queue was full
    std::atomic<uint64_t> cloudsBuilt{0};   ///< preprocessing runs that wrote a cloud
    std::atomic<uint64_t> cacheCorrupt{0};  ///< cache entries that failed their checks

    std::atomic<uint64_t> rendersDone{0};           ///< images rendered
    std::atomic<uint64_t> renderCacheHits{0};       ///< images served from the image cache
    std::atomic<uint64_t> renderNotModified{0};     ///< 304s to If-None-Match
    std::atomic<uint64_t> renderQueueRejected{0};   ///< 503s: the render queue was full
    std::atomic<uint64_t> renderDeadline{0};        ///< 503s: the deadline passed
    std::atomic<uint64_t> renderMicroseconds{0};    ///< time spent rendering, summed
    std::atomic<int64_t> rendersQueued{0};          ///< image requests waiting for an image worker
    std::atomic<int64_t> rendersRunning{0};         ///< image renders holding a render slot
    std::atomic<int64_t> streamSessionsOpen{0};     ///< WebSocket stream connections open now
    std::atomic<uint64_t> streamsStarted{0};        ///< `stream` requests that reached `cloud`
    std::atomic<uint64_t> streamFrames{0};          ///< chunk frames written
    std::atomic<uint64_t> streamChunks{0};          ///< chunks in those frames
    std::atomic<uint64_t> streamSamples{0};         ///< samples in those chunks
    std::atomic<uint64_t> streamBytes{0};           ///< frame bytes written (headers and payloads)
    std::atomic<int64_t> streamQueuedBytes{0};      ///< frame bytes sessions hold, not yet written
    std::atomic<int64_t> streamQueuedBytesPeak{0};  ///< the most streamQueuedBytes has been
    std::atomic<uint64_t> streamUnackedFramesPeak{0};  ///< the most frames one session had unacked

    /// One closed connection and why: "client", "timeout", "limit", "error", "shutdown".
    void connectionClosed(std::string_view reason);
    /// One answered request: its route pattern ("/api/v1/volumes/{name}"), status, duration.
    void request(std::string_view route, int status, double seconds);
    /// One stream that ended, by its `done` reason ("stop_rule", "end_of_cloud", "stopped").
    void streamDone(std::string_view reason);
    /// One `error` message sent on a stream, by its code ("bad_message", ...).
    void streamError(std::string_view code);
    /// Frame bytes a session queued (delta > 0) or wrote or dropped (delta < 0).
    void streamQueued(int64_t delta);
    /// A session now has `frames` frames sent and not acknowledged.
    void streamUnacked(uint64_t frames);

    /// Every metric in the Prometheus text exposition format.
    std::string text() const;

  private:
    void streamText(std::string& out) const;  ///< the stream metrics; mutex_ held

    mutable std::mutex mutex_;
    std::map<std::string, uint64_t> closed_;
    std::map<std::pair<std::string, int>, uint64_t> requests_;
    std::map<std::string, uint64_t> streamsDone_;
    std::map<std::string, uint64_t> streamErrors_;
    std::array<uint64_t, kLatencyBounds.size() + 1> buckets_{};  ///< not cumulative
    double latencySum_ = 0.0;
    uint64_t latencyCount_ = 0;
};

}  // namespace mcvr::http
