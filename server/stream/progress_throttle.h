#pragma once
// Which of the cache's progress reports a stream tells its client while the
// cloud is built: a new phase at once, the same phase again only when its
// fraction moved and at most every 200 ms, in the protocol's phase names.

#include <chrono>
#include <optional>
#include <string>

#include "protocol/server_messages.h"

namespace mcvr::server {

class ProgressThrottle {
  public:
    using Clock = std::chrono::steady_clock;

    /// The message to send for the cache's `phase` and `fraction` at `now`,
    /// if one is due.
    std::optional<protocol::Progress> next(const std::string& phase, double fraction,
                                           Clock::time_point now);

  private:
    std::string lastPhase_;
    double lastFraction_ = -1.0;
    Clock::time_point last_{};
};

}  // namespace mcvr::server
