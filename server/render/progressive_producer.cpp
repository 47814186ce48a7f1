#include "server/render/progressive_producer.h"

#include <algorithm>

#include "server/render/progressive_image.h"

namespace mcvr::server {

ProgressiveProducer::ProgressiveProducer(RenderService& renders, RenderParams params,
                                         ProgressiveStart start, Deliver deliver)
    : renders_(renders),
      params_(std::move(params)),
      start_(std::move(start)),
      deliver_(std::move(deliver)) {}

void ProgressiveProducer::run(Clock::time_point slotDeadline) {
    const RenderQueue::Slot slot = renders_.admit(slotDeadline);
    if (cancelled()) return;
    const auto cloud = renders_.loadCloud(start_.hash);
    ProgressiveImage image(cloud, params_);
    const uint64_t budget = std::min(start_.samples, image.budget());
    // A residual image's first frame is its coarse projection alone.
    if (!cloud->coarse) image.advance(std::min(budget, kFirstFrameSamples));
    Clock::time_point lastFrame{};
    uint64_t lastSamples = 0;
    bool first = true;
    while (!cancelled()) {
        const bool last = image.samples() >= budget;
        if (last || first || (image.samples() > lastSamples && frameDue(lastFrame))) {
            first = false;
            auto frame = std::make_shared<const RenderedImage>(image.encode());
            if (!waitForWriter()) return;
            lastFrame = Clock::now();
            lastSamples = frame->samples;
            deliver_(std::move(frame), last);
            if (last) return;
            continue;
        }
        image.advance(std::min(budget, image.samples() + kBlockSamples));
    }
}

void ProgressiveProducer::written(double frameSeconds) {
    {
        std::lock_guard lock(mutex_);
        writing_ = false;
        frameSeconds_ = frameSeconds;
    }
    writerIdle_.notify_all();
}

void ProgressiveProducer::cancel() {
    std::lock_guard lock(mutex_);
    cancelled_ = true;
    writerIdle_.notify_all();
}

bool ProgressiveProducer::frameDue(Clock::time_point lastFrame) {
    const double target = std::chrono::duration<double>(renders_.limits().frameInterval).count();
    std::lock_guard lock(mutex_);
    if (writing_) return false;
    const double interval = std::max(target, frameSeconds_);
    return std::chrono::duration<double>(Clock::now() - lastFrame).count() >= interval;
}

bool ProgressiveProducer::waitForWriter() {
    std::unique_lock lock(mutex_);
    writerIdle_.wait(lock, [this] { return !writing_ || cancelled(); });
    if (cancelled()) return false;
    writing_ = true;
    return true;
}

}  // namespace mcvr::server
