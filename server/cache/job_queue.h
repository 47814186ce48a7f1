#pragma once
// A bounded queue of background jobs run by a fixed set of worker threads:
// where the server preprocesses and checks clouds, away from the network
// threads. Submitting to a full queue fails at once, so that a burst of
// requests is answered 503 instead of growing a backlog without end.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace mcvr::server {

class JobQueue {
  public:
    JobQueue(int workers, size_t limit);
    ~JobQueue();  ///< stop()
    JobQueue(const JobQueue&) = delete;
    JobQueue& operator=(const JobQueue&) = delete;

    /// Queues `job`; false when `limit` jobs are already waiting or the
    /// queue is stopped.
    bool trySubmit(std::function<void()> job);
    /// Jobs waiting for a worker.
    size_t waiting() const;
    /// Whether stop() has begun: trySubmit fails for that, not for a full queue.
    bool stopped() const;
    /// What stop() does with the jobs still waiting for a worker.
    enum class Waiting { Discard, Run };
    /// Discards (or runs) the waiting jobs, lets the running ones finish and
    /// joins the workers. Later submissions fail.
    void stop(Waiting waiting = Waiting::Discard);

  private:
    void work();

    size_t limit_;
    mutable std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<std::function<void()>> jobs_;
    bool stopping_ = false;
    std::vector<std::thread> workers_;
};

}  // namespace mcvr::server
