#pragma once
// Per-connection rate control of a stream (DESIGN.md "Rate control"): an
// estimate of goodput from the client's acknowledgements, and from it the
// payload size of the next frame, so that one frame arrives about every
// target interval. It measures delivery, not the socket: a frame counts once
// the client says it has accumulated it, so a slow client is a slow link.

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>

namespace mcvr::server {

class RateControl {
  public:
    using Clock = std::chrono::steady_clock;

    explicit RateControl(double targetIntervalMs);

    /// Frame `sequence` of `bytes` was handed to the socket at `t`.
    void sent(uint64_t sequence, uint64_t bytes, Clock::time_point t);
    /// The client acknowledged every frame up to `sequence` at `t`. Acks of
    /// frames not sent, or already acknowledged, are ignored.
    void acked(uint64_t sequence, Clock::time_point t);

    /// Bytes the next frame should carry: goodput times the target
    /// interval, at most four times the largest frame sent so far (so that a
    /// first estimate from tiny frames cannot overshoot the link). Nothing
    /// before the first acknowledgement: the first frame is one chunk.
    std::optional<double> frameBytes() const;
    /// The goodput estimate in bytes per second (0 before the first ack).
    double goodput() const { return goodput_; }
    /// Frames sent and not yet acknowledged.
    uint64_t unacked() const { return uint64_t(inFlight_.size()); }

  private:
    struct InFlight {
        uint64_t sequence;
        uint64_t bytes;
        Clock::time_point sent;
    };

    struct AckEvent {
        Clock::time_point time;
        uint64_t bytes;  ///< acknowledged at `time`
    };

    double intervalS_;
    double goodput_ = 0.0;
    double largestFrame_ = 0.0;
    std::deque<InFlight> inFlight_;
    /// The last few acks, preceded by where their span starts.
    std::deque<AckEvent> acks_;
};

}  // namespace mcvr::server
