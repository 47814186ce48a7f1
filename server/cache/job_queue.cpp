#include "server/cache/job_queue.h"

namespace mcvr::server {

JobQueue::JobQueue(int workers, size_t limit) : limit_(limit) {
    for (int i = 0; i < workers; ++i) workers_.emplace_back([this] { work(); });
}

JobQueue::~JobQueue() {
    stop();
}

bool JobQueue::trySubmit(std::function<void()> job) {
    {
        std::lock_guard lock(mutex_);
        if (stopping_ || jobs_.size() >= limit_) return false;
        jobs_.push_back(std::move(job));
    }
    ready_.notify_one();
    return true;
}

bool JobQueue::stopped() const {
    std::lock_guard lock(mutex_);
    return stopping_;
}

size_t JobQueue::waiting() const {
    std::lock_guard lock(mutex_);
    return jobs_.size();
}

void JobQueue::stop(Waiting waiting) {
    std::deque<std::function<void()>> discarded;
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        if (waiting == Waiting::Discard) discarded.swap(jobs_);
    }
    // Destroyed outside the lock: a job may own what submits more work.
    ready_.notify_all();
    for (auto& w : workers_)
        if (w.joinable()) w.join();
}

void JobQueue::work() {
    for (;;) {
        std::function<void()> job;
        {
            std::unique_lock lock(mutex_);
            ready_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
            if (jobs_.empty()) return;
            job = std::move(jobs_.front());
            jobs_.pop_front();
        }
        job();  // jobs catch their own errors: a worker never dies of one
    }
}

}  // namespace mcvr::server
