#include "server/stream/send_queue.h"

namespace mcvr::server {

SendQueue::~SendQueue() {
    metrics_.queued(-int64_t(frameBytes_));
}

void SendQueue::push(std::shared_ptr<const OutgoingMessage> message) {
    frameBytes_ += message->frameBytes();
    if (message->frame) metrics_.queued(int64_t(message->frameBytes()));
    queue_.push_back(std::move(message));
}

std::shared_ptr<const OutgoingMessage> SendQueue::beginWrite(Clock::time_point now) {
    if (writing_ || queue_.empty()) return nullptr;
    writing_ = true;
    writeStart_ = now;
    return queue_.front();
}

std::shared_ptr<const OutgoingMessage> SendQueue::endWrite() {
    if (!writing_) return nullptr;
    writing_ = false;
    auto message = std::move(queue_.front());
    queue_.pop_front();
    release(*message);
    return message;
}

// The message being written stays: its completion is still to come, and
// pops it.
void SendQueue::dropUnwritten() {
    const auto first = queue_.begin() + (writing_ ? 1 : 0);
    for (auto it = first; it != queue_.end(); ++it) release(**it);
    queue_.erase(first, queue_.end());
}

void SendQueue::release(const OutgoingMessage& message) {
    if (!message.frame) return;
    frameBytes_ -= message.frameBytes();
    metrics_.queued(-int64_t(message.frameBytes()));
}

}  // namespace mcvr::server
