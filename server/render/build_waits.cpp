#include "server/render/build_waits.h"

#include <utility>
#include <vector>

namespace mcvr::server {

BuildWaits::BuildWaits(std::chrono::milliseconds poll) : poll_(poll), thread_([this] { run(); }) {}

BuildWaits::~BuildWaits() {
    stop();
}

void BuildWaits::add(Clock::time_point deadline, std::function<bool()> settled,
                     std::function<void(GiveUp)> giveUp) {
    {
        std::lock_guard lock(mutex_);
        if (!stopping_) {
            waits_.push_back({deadline, std::move(settled), std::move(giveUp)});
            return;
        }
    }
    giveUp(GiveUp::Stopping);
}

size_t BuildWaits::size() const {
    std::lock_guard lock(mutex_);
    return waits_.size();
}

void BuildWaits::stop() {
    std::list<Wait> left;
    {
        std::lock_guard lock(mutex_);
        if (stopping_ && !thread_.joinable()) return;
        stopping_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
    {
        std::lock_guard lock(mutex_);
        left.swap(waits_);
    }
    for (Wait& w : left) w.giveUp(GiveUp::Stopping);
}

void BuildWaits::run() {
    std::unique_lock lock(mutex_);
    while (!stopping_) {
        wake_.wait_for(lock, poll_, [this] { return stopping_; });
        if (stopping_) break;
        lock.unlock();
        pollAll();
        lock.lock();
    }
}

void BuildWaits::pollAll() {
    // Only this thread removes waits, and list nodes stay put while others
    // append, so the callbacks can run without the lock.
    std::vector<std::list<Wait>::iterator> polled, finished;
    {
        std::lock_guard lock(mutex_);
        for (auto it = waits_.begin(); it != waits_.end(); ++it) polled.push_back(it);
    }
    const auto now = Clock::now();
    for (auto it : polled) {
        if (it->settled()) {
            finished.push_back(it);
        } else if (now > it->deadline) {
            it->giveUp(GiveUp::Deadline);
            finished.push_back(it);
        }
    }
    std::lock_guard lock(mutex_);
    for (auto it : finished) waits_.erase(it);
}

}  // namespace mcvr::server
