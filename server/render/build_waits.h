#pragma once
// Image requests whose cloud is still being built wait here, off the
// network threads and without holding an image worker, until the build has
// ended or their deadline has passed. One thread looks at every waiting
// request a few times a second: builds take seconds, so a short poll costs
// less than a completion hook through the cache and its replicas' locks.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <list>
#include <mutex>
#include <thread>

namespace mcvr::server {

class BuildWaits {
  public:
    using Clock = std::chrono::steady_clock;
    /// Why a wait ended without its build: the deadline passed, or stop().
    enum class GiveUp { Deadline, Stopping };

    explicit BuildWaits(std::chrono::milliseconds poll = std::chrono::milliseconds(20));
    ~BuildWaits();  ///< stop()
    BuildWaits(const BuildWaits&) = delete;
    BuildWaits& operator=(const BuildWaits&) = delete;

    /// Calls `settled` on the waiting thread at each poll until it returns
    /// true (it has answered the request), or `giveUp` once `deadline`
    /// passes or the waits stop. Each wait ends in exactly one of the two.
    /// After stop(), `giveUp(Stopping)` is called at once.
    void add(Clock::time_point deadline, std::function<bool()> settled,
             std::function<void(GiveUp)> giveUp);
    /// Requests waiting now.
    size_t size() const;
    /// Gives up every wait (GiveUp::Stopping) and joins the thread.
    void stop();

  private:
    struct Wait {
        Clock::time_point deadline;
        std::function<bool()> settled;
        std::function<void(GiveUp)> giveUp;
    };
    void run();
    /// Polls every wait once, outside the lock; ends the settled and expired ones.
    void pollAll();

    std::chrono::milliseconds poll_;
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::list<Wait> waits_;
    bool stopping_ = false;
    std::thread thread_;
};

}  // namespace mcvr::server
