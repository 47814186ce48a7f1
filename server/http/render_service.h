#pragma once
// Server-side rendering for thin clients: the image of a volume for a
// RenderParams, drawn from the cached cloud of that volume exactly as
// `mcvr-server render CLOUD --samples N` draws it (same prefix, same
// accumulators, same Eq. 15, same encoder), so the two give equal pixels.
//
// A request is answered, in order of cost: 304 when If-None-Match holds the
// image's ETag, the image cache when the same image was made before, else a
// render under the render queue's admission and the request's deadline.
// Renders run on the calling (network) thread: a request holds its thread
// while it waits for a slot and while it renders.

#include <chrono>
#include <string>

#include "server/http/cloud_cache.h"
#include "server/http/http_message.h"
#include "server/http/image_cache.h"
#include "server/http/loaded_clouds.h"
#include "server/http/render_limits.h"
#include "server/http/render_params.h"
#include "server/http/render_queue.h"
#include "server/http/server_metrics.h"
#include "server/http/volume_catalogue.h"
#include "server/http/volume_tokens.h"

namespace mcvr::http {

class RenderService {
  public:
    /// Reads limits.tokensFile when it is set (throws Error as VolumeTokens does).
    RenderService(const RenderLimits& limits, CloudCache& clouds, ServerMetrics& metrics);

    const RenderLimits& limits() const { return limits_; }
    const VolumeTokens& tokens() const { return tokens_; }

    /// The response to `request` for the image `params` of `volume`: 200
    /// with the image and X-Samples, X-Estimated-RMSE, ETag, Cache-Control;
    /// 304; or a JSON error (401/403 from the tokens, 500 build_failed, 503
    /// not_ready while the cloud is built, busy when the queue is full,
    /// deadline_exceeded).
    Response respond(const CatalogueVolume& volume, const RenderParams& params,
                     const Request& request);

  private:
    using Clock = std::chrono::steady_clock;

    std::string readyCloud(const CatalogueVolume& volume, const CloudParams& cloud);
    std::shared_ptr<const RenderedImage> render(const std::string& hash, const RenderParams& params,
                                                uint64_t samples, Clock::time_point deadline);

    RenderLimits limits_;
    CloudCache& clouds_;
    ServerMetrics& metrics_;
    VolumeTokens tokens_;
    ImageCache images_;
    RenderQueue queue_;
    LoadedClouds loaded_;
};

}  // namespace mcvr::http
