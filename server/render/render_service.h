#pragma once
// Server-side rendering for thin clients: the image of a volume for a
// RenderParams, drawn from the cached cloud of that volume exactly as
// `mcvr-server render CLOUD --samples N` draws it (same prefix, same
// accumulators, same Eq. 15, same encoder), so the two give equal pixels.
//
// A request is answered, in order of cost: 304 when If-None-Match holds the
// image's ETag, the image cache when the same image was made before, else a
// render under the render queue's admission and the request's deadline. A
// request whose cloud is not built yet waits for the build (BuildWaits),
// sharing it with every other request for that cloud, and is refused with
// 503 not_ready only once its deadline has passed.
// The first two are answered on the network thread; a render runs on one
// of the service's image workers and its response comes back to the
// connection later (a Deferred), so network threads never wait for a
// render. Progressive streams run on the service's stream workers
// (ProgressiveSession). Both take the same render slots, so at most
// `concurrency` renders run at once whatever asks for them.

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "server/cache/cloud_cache.h"
#include "server/cache/job_queue.h"
#include "server/catalogue/volume_catalogue.h"
#include "server/net/http_message.h"
#include "server/net/json_error.h"
#include "server/net/router.h"
#include "server/render/build_waits.h"
#include "server/render/image_cache.h"
#include "server/render/loaded_clouds.h"
#include "server/render/render_limits.h"
#include "server/render/render_metrics.h"
#include "server/render/render_params.h"
#include "server/render/render_queue.h"

namespace mcvr::server {

/// What a progressive stream renders: the cloud by hash and the samples of
/// its last frame (the stopping rule's budget, at most the cloud; for a
/// residual cloud's auto count, at most what the cloud's header gives,
/// ProgressiveImage::budget()).
struct ProgressiveStart {
    std::string hash;
    uint64_t samples = 0;
};

class RenderService {
  public:
    RenderService(const RenderLimits& limits, CloudCache& clouds, RenderMetrics& metrics);

    const RenderLimits& limits() const { return limits_; }

    /// The response to `request` for the image `params` of `volume` (which
    /// the request may see: VolumeAccess opened it): 200
    /// with the image and X-Samples, X-Estimated-RMSE, ETag, Cache-Control;
    /// 304; or a JSON error (500 build_failed, 503 not_ready when the cloud's
    /// build outlasts the deadline, busy when the queue is full,
    /// deadline_exceeded, shutting_down). At once when no render is needed,
    /// else as the Deferred that waits for the build and renders on an image
    /// worker.
    std::variant<Response, Deferred> answer(const CatalogueVolume& volume,
                                            const RenderParams& params, const Request& request);

    using Clock = std::chrono::steady_clock;

    /// The cloud and budget of a progressive stream of `params`; throws as
    /// respond() does while the cloud is not ready.
    ProgressiveStart startProgressive(const CatalogueVolume& volume, const RenderParams& params);
    /// Runs `job` (a stream's accumulation) on one of the service's
    /// `concurrency` stream workers; false when `queueLimit` streams already
    /// wait for one.
    bool submitProgressive(std::function<void()> job);
    /// A render slot, waiting until `deadline`; throws HttpError 503 busy
    /// when the line is full, deadline_exceeded when the deadline passes.
    RenderQueue::Slot admit(Clock::time_point deadline);
    /// The checked cloud `hash` in memory; throws 503 not_ready while its
    /// file is being checked again.
    std::shared_ptr<const LoadedCloud> loadCloud(const std::string& hash);
    /// Refuses renders still waiting for a slot, answers the queued image
    /// requests with 503 shutting_down, discards waiting streams and joins
    /// the workers (the streams' sessions must have been told to stop).
    void stop();

  private:
    /// An admitted image request on its way to a render.
    struct ImageJob {
        protocol::CloudParams cloud;
        RenderParams params;
        Clock::time_point deadline;
        unsigned version = 11;
        bool credentialed = false;  ///< asked with Authorization: a private answer
        Responder done;
    };
    /// Answers `job` when its cloud's build has ended (image cache, render,
    /// or build_failed) and returns true; false while it is still building.
    bool settle(const CatalogueVolume& volume, const ImageJob& job);
    void waitForBuild(const CatalogueVolume& volume, const ImageJob& job);
    void submitRender(const std::string& hash, std::optional<uint64_t> samples,
                      const std::string& etag, const ImageJob& job);
    static HttpError buildFailed(const CatalogueVolume& volume, const protocol::CloudParams& cloud,
                                 const CloudStatus& s);
    /// 503 not_ready; `when` is appended to the message's description of the build.
    static HttpError notReady(const CatalogueVolume& volume, const protocol::CloudParams& cloud,
                              const CloudStatus& s, const char* when);
    StringResponse imageResponse(const RenderedImage& image, const std::string& etag,
                                 unsigned version, bool credentialed) const;
    /// Counts one more image request in, unless `concurrency + queueLimit`
    /// are already running or waiting.
    bool admitImage();
    /// The 503 for a full queue, counted.
    HttpError busy();
    /// The 503 for a render refused because the server is stopping.
    static HttpError shuttingDown();
    std::string readyCloud(const CatalogueVolume& volume, const protocol::CloudParams& cloud);
    std::shared_ptr<const RenderedImage> render(const std::string& hash, const RenderParams& params,
                                                std::optional<uint64_t> samples,
                                                Clock::time_point deadline);

    RenderLimits limits_;
    CloudCache& clouds_;
    RenderMetrics& metrics_;
    ImageCache images_;
    RenderQueue queue_;
    LoadedClouds loaded_;
    std::atomic<int> admittedImages_{0};  ///< image jobs queued or running
    JobQueue imageWorkers_;
    JobQueue streamWorkers_;
    BuildWaits builds_;  ///< last: its callbacks use the members above
};

}  // namespace mcvr::server
