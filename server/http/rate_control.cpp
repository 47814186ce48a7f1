#include "server/http/rate_control.h"

#include <algorithm>

namespace mcvr::http {
namespace {

// Weight of the newest goodput sample: half-life of about two frames, so
// the estimate follows a link that changes within a second at 250 ms frames.
constexpr double kNewSampleWeight = 0.3;
// A frame may be at most this many times the largest one sent before.
constexpr double kMaxGrowth = 4.0;

}  // namespace

RateControl::RateControl(double targetIntervalMs) : intervalS_(targetIntervalMs / 1000.0) {}

void RateControl::sent(uint64_t sequence, uint64_t bytes, Clock::time_point t) {
    inFlight_.push_back({sequence, bytes, t});
    largestFrame_ = std::max(largestFrame_, double(bytes));
}

void RateControl::acked(uint64_t sequence, Clock::time_point t) {
    if (inFlight_.empty() || inFlight_.front().sequence > sequence) return;
    // The frames' bytes were delivered between the later of the first one's
    // send and the previous ack, and now: while frames queue behind each
    // other, the gap between acks is the time the link took for them.
    const Clock::time_point first = inFlight_.front().sent;
    const Clock::time_point from = lastAck_ ? std::max(*lastAck_, first) : first;
    uint64_t bytes = 0;
    while (!inFlight_.empty() && inFlight_.front().sequence <= sequence) {
        bytes += inFlight_.front().bytes;
        inFlight_.pop_front();
    }
    const double seconds = std::max(1e-6, std::chrono::duration<double>(t - from).count());
    const double sample = double(bytes) / seconds;
    goodput_ =
        goodput_ == 0.0 ? sample : (1.0 - kNewSampleWeight) * goodput_ + kNewSampleWeight * sample;
    lastAck_ = t;
}

std::optional<double> RateControl::frameBytes() const {
    if (goodput_ == 0.0) return std::nullopt;
    return std::min(goodput_ * intervalS_, kMaxGrowth * largestFrame_);
}

}  // namespace mcvr::http
