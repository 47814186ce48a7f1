#include "server/render/render_queue.h"

#include <algorithm>

namespace mcvr::server {

RenderQueue::RenderQueue(int concurrency, size_t queueLimit)
    : concurrency_(std::max(1, concurrency)), queueLimit_(queueLimit) {}

RenderQueue::Slot::~Slot() {
    if (queue_) queue_->release();
}

RenderQueue::Slot RenderQueue::acquire(Clock::time_point deadline, Refusal* why) {
    std::unique_lock lock(mutex_);
    *why = Refusal::None;
    if (closed_) {
        *why = Refusal::Closed;
        return Slot(nullptr);
    }
    if (running_ < concurrency_) {
        ++running_;
        return Slot(this);
    }
    if (waiting_ >= queueLimit_) {
        *why = Refusal::Full;
        return Slot(nullptr);
    }
    ++waiting_;
    const bool got =
        freed_.wait_until(lock, deadline, [this] { return closed_ || running_ < concurrency_; });
    --waiting_;
    if (closed_) {
        *why = Refusal::Closed;
        return Slot(nullptr);
    }
    if (!got) {
        *why = Refusal::Deadline;
        return Slot(nullptr);
    }
    ++running_;
    return Slot(this);
}

void RenderQueue::release() {
    {
        std::lock_guard lock(mutex_);
        --running_;
    }
    freed_.notify_one();
}

void RenderQueue::close() {
    {
        std::lock_guard lock(mutex_);
        closed_ = true;
    }
    freed_.notify_all();
}

int RenderQueue::running() const {
    std::lock_guard lock(mutex_);
    return running_;
}

size_t RenderQueue::waiting() const {
    std::lock_guard lock(mutex_);
    return waiting_;
}

}  // namespace mcvr::server
