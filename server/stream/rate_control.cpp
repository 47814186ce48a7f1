#include "server/stream/rate_control.h"

#include <algorithm>

namespace mcvr::server {
namespace {

// Weight of the newest goodput sample: half-life of about two frames, so
// the estimate follows a link that changes within a second at 250 ms frames.
constexpr double kNewSampleWeight = 0.3;
// A frame may be at most this many times the largest one sent before.
constexpr double kMaxGrowth = 4.0;
// Acks a goodput sample spans.
constexpr size_t kAckWindow = 4;

}  // namespace

RateControl::RateControl(double targetIntervalMs) : intervalS_(targetIntervalMs / 1000.0) {}

void RateControl::sent(uint64_t sequence, uint64_t bytes, Clock::time_point t) {
    // After an idle spell (nothing in flight) the time between the last ack
    // and the next one is not delivery time: measure afresh from this send.
    if (inFlight_.empty()) acks_.clear();
    inFlight_.push_back({sequence, bytes, t});
    largestFrame_ = std::max(largestFrame_, double(bytes));
}

void RateControl::acked(uint64_t sequence, Clock::time_point t) {
    if (inFlight_.empty() || inFlight_.front().sequence > sequence) return;
    const Clock::time_point firstSent = inFlight_.front().sent;
    uint64_t bytes = 0;
    while (!inFlight_.empty() && inFlight_.front().sequence <= sequence) {
        bytes += inFlight_.front().bytes;
        inFlight_.pop_front();
    }
    if (acks_.empty()) acks_.push_back({firstSent, 0});  // delivery began with the send
    acks_.push_back({t, bytes});
    while (acks_.size() > kAckWindow + 1) acks_.pop_front();
    // Bytes acknowledged over the span of the last few acks: a client that
    // acks two frames at once (the second arrived while it added the first)
    // does not look like an infinitely fast link.
    uint64_t windowBytes = 0;
    for (size_t i = 1; i < acks_.size(); ++i) windowBytes += acks_[i].bytes;
    const double seconds =
        std::max(1e-6, std::chrono::duration<double>(t - acks_.front().time).count());
    const double sample = double(windowBytes) / seconds;
    goodput_ =
        goodput_ == 0.0 ? sample : (1.0 - kNewSampleWeight) * goodput_ + kNewSampleWeight * sample;
}

std::optional<double> RateControl::frameBytes() const {
    if (goodput_ == 0.0) return std::nullopt;
    return std::min(goodput_ * intervalS_, kMaxGrowth * largestFrame_);
}

}  // namespace mcvr::server
