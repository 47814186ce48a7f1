#pragma once
// The cloud streams' counters: sessions open, frames, chunks, samples and
// bytes written, the frame bytes queued, and streams ended and errors sent
// by reason. Atomics or behind one mutex, so sessions update them freely.

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

namespace mcvr::server {

class StreamMetrics {
  public:
    std::atomic<int64_t> sessionsOpen{0};        ///< WebSocket stream connections open now
    std::atomic<uint64_t> started{0};            ///< `stream` requests that reached `cloud`
    std::atomic<uint64_t> frames{0};             ///< chunk frames written
    std::atomic<uint64_t> chunks{0};             ///< chunks in those frames
    std::atomic<uint64_t> samples{0};            ///< samples in those chunks
    std::atomic<uint64_t> bytes{0};              ///< frame bytes written (headers and payloads)
    std::atomic<int64_t> queuedBytes{0};         ///< frame bytes sessions hold, not yet written
    std::atomic<int64_t> queuedBytesPeak{0};     ///< the most queuedBytes has been
    std::atomic<uint64_t> unackedFramesPeak{0};  ///< the most frames one session had unacked

    /// One stream that ended, by its `done` reason ("stop_rule", "end_of_cloud", "stopped").
    void done(std::string_view reason);
    /// One `error` message sent on a stream, by its code ("bad_message", ...).
    void error(std::string_view code);
    /// Frame bytes a session queued (delta > 0) or wrote or dropped (delta < 0).
    void queued(int64_t delta);
    /// A session now has `framesUnacked` frames sent and not acknowledged.
    void unacked(uint64_t framesUnacked);

    /// The mcvr_stream* metrics in the Prometheus text format, appended to `out`.
    void text(std::string& out) const;

  private:
    mutable std::mutex mutex_;
    std::map<std::string, uint64_t> done_;
    std::map<std::string, uint64_t> errors_;
};

}  // namespace mcvr::server
