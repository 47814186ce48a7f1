#include "server/stream/progress_throttle.h"

#include <algorithm>

namespace mcvr::server {
namespace {

constexpr auto kMinInterval = std::chrono::milliseconds(200);

// The cache's phases in the protocol's words: hashing, checking and a
// residual cloud's fit read the volume or the file like a scan; waiting for
// another replica's lock is waiting in a queue.
std::optional<protocol::ProgressPhase> protocolPhase(const std::string& phase) {
    using protocol::ProgressPhase;
    if (phase == "queued" || phase == "lock") return ProgressPhase::Queued;
    if (phase == "hash" || phase == "verify" || phase == "scan" || phase == "fit")
        return ProgressPhase::Scan;
    if (phase == "sample") return ProgressPhase::Sample;
    if (phase == "write") return ProgressPhase::Write;
    return std::nullopt;
}

}  // namespace

std::optional<protocol::Progress> ProgressThrottle::next(const std::string& phase, double fraction,
                                                         Clock::time_point now) {
    const auto p = protocolPhase(phase);
    if (!p || (phase == lastPhase_ && (fraction == lastFraction_ || now - last_ < kMinInterval)))
        return std::nullopt;
    lastPhase_ = phase;
    lastFraction_ = fraction;
    last_ = now;
    return protocol::Progress{*p, std::clamp(fraction, 0.0, 1.0)};
}

}  // namespace mcvr::server
