#pragma once
// The worker's half of a progressive image stream, shared by the multipart
// stream (ProgressiveSession) and the WebSocket one (RenderSocketSession):
// on a render service stream worker, under a render slot, it adds the
// cloud's samples block by block into one image and hands a frame to the
// session whenever the frame before it has been written and the frame
// interval has passed, until the budget. Never on a network thread.
//
// The interval is the target (RenderLimits::frameInterval) or, when the
// connection delivers a frame more slowly than that, the time a frame takes
// on it at the goodput the session measures (RateControl over its writes),
// so a slow link gets fewer frames of more samples each.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>

#include "server/render/image_cache.h"
#include "server/render/render_params.h"
#include "server/render/render_service.h"

namespace mcvr::server {

class ProgressiveProducer {
  public:
    using Clock = std::chrono::steady_clock;
    /// Called on the worker with each frame; `last` for the one at the
    /// budget. The session writes it and then calls written().
    using Deliver = std::function<void(std::shared_ptr<const RenderedImage> frame, bool last)>;

    /// The first frame comes after this many samples (an image at once); a
    /// residual image's comes at once, its coarse projection alone.
    static constexpr uint64_t kFirstFrameSamples = uint64_t(1) << 16;
    /// Samples added between two looks at the clock and the cancel flag.
    static constexpr uint64_t kBlockSamples = uint64_t(1) << 16;

    ProgressiveProducer(RenderService& renders, RenderParams params, ProgressiveStart start,
                        Deliver deliver);

    /// Runs until the last frame is delivered or cancel(); waits for a slot
    /// until `slotDeadline`. Throws HttpError (busy, deadline_exceeded,
    /// not_ready) and what loading the cloud throws.
    void run(Clock::time_point slotDeadline);
    /// The frame delivered last is written; at the goodput measured it
    /// takes `frameSeconds` on the connection.
    void written(double frameSeconds);
    /// Stops run() at its next block or wait. Safe from any thread.
    void cancel();
    bool cancelled() const { return cancelled_.load(); }

  private:
    bool frameDue(Clock::time_point lastFrame);
    bool waitForWriter();

    RenderService& renders_;
    RenderParams params_;
    ProgressiveStart start_;
    Deliver deliver_;
    std::atomic<bool> cancelled_{false};
    std::mutex mutex_;
    std::condition_variable writerIdle_;
    bool writing_ = false;       ///< a frame is delivered and not yet written
    double frameSeconds_ = 0.0;  ///< a frame's time on the link at the measured goodput
};

}  // namespace mcvr::server
