#pragma once
// The messages of one stream connection waiting to be written, with the
// one write in flight at their head. Frame bytes count in the streams'
// queued-bytes metric from the moment they are queued until they are
// written or dropped.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>

#include "server/stream/stream_action.h"
#include "server/stream/stream_metrics.h"

namespace mcvr::server {

class SendQueue {
  public:
    using Clock = std::chrono::steady_clock;

    explicit SendQueue(StreamMetrics& metrics) : metrics_(metrics) {}
    ~SendQueue();  ///< frames never written leave the metric
    SendQueue(const SendQueue&) = delete;
    SendQueue& operator=(const SendQueue&) = delete;

    void push(std::shared_ptr<const OutgoingMessage> message);
    size_t size() const { return queue_.size(); }
    bool empty() const { return queue_.empty(); }
    bool writing() const { return writing_; }
    /// When the write in flight began.
    Clock::time_point writeStart() const { return writeStart_; }

    /// The message at the head, now in flight; null while one is in flight
    /// or when there is none.
    std::shared_ptr<const OutgoingMessage> beginWrite(Clock::time_point now);
    /// The write in flight finished: its message leaves the queue and is
    /// returned; null when no write was in flight.
    std::shared_ptr<const OutgoingMessage> endWrite();
    /// The write in flight failed: its message stays, and nothing is in flight.
    void writeFailed() { writing_ = false; }
    /// Drops every message no write has begun on.
    void dropUnwritten();

  private:
    void release(const OutgoingMessage& message);

    StreamMetrics& metrics_;
    std::deque<std::shared_ptr<const OutgoingMessage>> queue_;
    bool writing_ = false;
    Clock::time_point writeStart_{};
    uint64_t frameBytes_ = 0;  ///< of the frames in queue_
};

}  // namespace mcvr::server
