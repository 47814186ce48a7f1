#pragma once
// Admission for renders: at most `concurrency` run at once and at most
// `queueLimit` wait for a slot. A request that finds the line full is
// refused at once (the route answers 503 with Retry-After) rather than
// growing a backlog, and one whose deadline passes while it waits gives up.
// The waits happen on worker threads, never on the network threads.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>

namespace mcvr::server {

class RenderQueue {
  public:
    using Clock = std::chrono::steady_clock;

    RenderQueue(int concurrency, size_t queueLimit);

    /// A held slot; released when it goes.
    class Slot {
      public:
        explicit Slot(RenderQueue* queue) : queue_(queue) {}
        Slot(Slot&& other) noexcept : queue_(other.queue_) { other.queue_ = nullptr; }
        Slot(const Slot&) = delete;
        Slot& operator=(const Slot&) = delete;
        Slot& operator=(Slot&&) = delete;
        ~Slot();
        explicit operator bool() const { return queue_ != nullptr; }

      private:
        RenderQueue* queue_;
    };

    enum class Refusal { None, Full, Deadline, Closed };
    /// A slot, waiting for one until `deadline`; an empty slot and the
    /// reason when the line is full, the deadline passed or the queue closed.
    Slot acquire(Clock::time_point deadline, Refusal* why);
    /// Refuses every later acquire() and wakes the waiting ones: the server
    /// is shutting down and must not wait for their deadlines.
    void close();

    int running() const;
    size_t waiting() const;

  private:
    void release();

    const int concurrency_;
    const size_t queueLimit_;
    mutable std::mutex mutex_;
    std::condition_variable freed_;
    int running_ = 0;
    size_t waiting_ = 0;
    bool closed_ = false;
};

}  // namespace mcvr::server
