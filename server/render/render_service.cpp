#include "server/render/render_service.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <optional>

#include "server/cache/cloud_download.h"
#include "server/catalogue/volume_access.h"
#include "server/net/json_error.h"
#include "server/render/progressive_image.h"

namespace mcvr::server {
namespace {

using beast_http::status;

// The image follows the volume's name, whose cloud can change when the
// volume's file does: caches keep it an hour and revalidate by ETag. An
// answer to a request with credentials (a guarded volume's token) is for
// its browser alone: "public" would let a shared cache hand it to anyone.
constexpr const char* kCacheControl = "public, max-age=3600";
constexpr const char* kPrivateCacheControl = "private, max-age=3600";

bool hasCredentials(const Request& request) {
    return VolumeAccess::credentialed(request);
}

// X-ray images are projected in blocks of this many samples, the deadline
// checked between them; counts are exact integers, so the blocks do not
// change the image (Film::splitInvariant).
constexpr uint64_t kDeadlineBlock = uint64_t(1) << 20;

[[noreturn]] void deadlinePassed(const RenderLimits& limits) {
    HttpError e(ApiError::DeadlineExceeded,
                "the render did not finish within the server's " +
                    std::to_string(limits.deadline.count()) +
                    " ms deadline (--render-deadline): ask for fewer samples or pixels, or "
                    "try again when the server is less busy");
    e.retryAfter = 1;
    throw e;
}

// Appending piece by piece: GCC 12 warns (-Wrestrict, falsely) on "\"" + string&&.
std::string quoted(const std::string& tag) {
    std::string s(1, '"');
    s.append(tag);
    s.push_back('"');
    return s;
}

template <class Message>
void setImageHeaders(Message& m, const std::string& etag, const RenderedImage* image,
                     bool credentialed) {
    m.set(beast_http::field::server, "mcvr-server");
    m.set(beast_http::field::etag, etag);
    m.set(beast_http::field::cache_control, credentialed ? kPrivateCacheControl : kCacheControl);
    m.set(beast_http::field::vary, "Accept");
    if (!image) return;
    m.set(beast_http::field::content_type, image->mediaType);
    m.set("X-Samples", std::to_string(image->samples));
    m.set("X-Estimated-RMSE", rmseHeaderValue(image->estimatedRms));
}

// Split-invariant (X-ray) images are added block by block with the
// deadline checked between blocks. Shaded and depth images are added in one
// go, as the offline renderer adds them: their float sums depend on the
// split, so splitting here would change the last bits. `samples` none takes
// what the params ask of the cloud (a residual cloud's auto count).
RenderedImage renderImage(std::shared_ptr<const LoadedCloud> cloud, const RenderParams& p,
                          std::optional<uint64_t> samples,
                          std::chrono::steady_clock::time_point deadline,
                          const RenderLimits& limits) {
    ProgressiveImage image(std::move(cloud), p);
    const uint64_t total = samples.value_or(image.budget());
    const uint64_t block = image.splitInvariant() ? kDeadlineBlock : total;
    while (image.samples() < total) {
        if (std::chrono::steady_clock::now() > deadline) deadlinePassed(limits);
        image.advance(std::min(total, image.samples() + block));
    }
    return image.encode();
}

}  // namespace

RenderService::RenderService(const RenderLimits& limits, CloudCache& clouds, RenderMetrics& metrics)
    : limits_(limits),
      clouds_(clouds),
      metrics_(metrics),
      images_(limits.imageCacheBytes),
      queue_(limits.concurrency, limits.queueLimit),
      loaded_(limits.loadedClouds),
      // admitImage() is what bounds the image jobs; their queue has no limit of its own.
      imageWorkers_(std::max(1, limits.concurrency), std::numeric_limits<size_t>::max()),
      streamWorkers_(limits.concurrency, limits.queueLimit) {}

HttpError RenderService::buildFailed(const CatalogueVolume& volume,
                                     const protocol::CloudParams& cloud, const CloudStatus& s) {
    return HttpError(ApiError::BuildFailed, "preprocessing " + volume.name + " (" +
                                                cloud.canonical() + ") failed: " + s.error);
}

HttpError RenderService::notReady(const CatalogueVolume& volume, const protocol::CloudParams& cloud,
                                  const CloudStatus& s, const char* when) {
    char progress[16];
    std::snprintf(progress, sizeof progress, "%.0f%%", 100.0 * s.progress);
    HttpError wait(ApiError::NotReady, "the cloud of " + volume.name + " (" + cloud.canonical() +
                                           ") is being prepared (phase " + s.phase + ", " +
                                           progress + ")" + when +
                                           ": try again after Retry-After seconds");
    wait.retryAfter = 2;
    return wait;
}

std::string RenderService::readyCloud(const CatalogueVolume& volume,
                                      const protocol::CloudParams& cloud) {
    const CloudStatus s = clouds_.request(volume, cloud, true, CloudQuota::Exempt);
    if (s.state == CloudStatus::State::Ready) return s.hash;
    if (s.state == CloudStatus::State::Failed) throw buildFailed(volume, cloud, s);
    throw notReady(volume, cloud, s, "");
}

std::variant<Response, Deferred> RenderService::answer(const CatalogueVolume& volume,
                                                       const RenderParams& params,
                                                       const Request& request) {
    const auto deadline = Clock::now() + limits_.deadline;
    const protocol::CloudParams cloud = params.cloud(limits_);
    const CloudStatus s = clouds_.request(volume, cloud, true, CloudQuota::Exempt);
    if (s.state == CloudStatus::State::Failed) throw buildFailed(volume, cloud, s);
    if (s.state == CloudStatus::State::Ready) {
        const std::optional<uint64_t> samples = params.knownSamples(cloud);
        const std::string etag = quoted(hash128Hex(s.hash + "|" + params.canonical(samples)));
        if (auto inm = request.find(beast_http::field::if_none_match);
            inm != request.end() && noneMatchHits(inm->value(), etag)) {
            ++metrics_.renderNotModified;
            EmptyResponse notModified{status::not_modified, request.version()};
            setImageHeaders(notModified, etag, nullptr, hasCredentials(request));
            return notModified;
        }
        if (auto image = images_.find(etag)) {
            ++metrics_.renderCacheHits;
            return imageResponse(*image, etag, request.version(), hasCredentials(request));
        }
        // The cloud is ready and the image not cached: straight to a render.
        return Deferred([this, hash = s.hash, samples, etag, cloud, params, deadline,
                         version = request.version(),
                         privately = hasCredentials(request)](Responder done) {
            if (imageWorkers_.stopped()) return done(errorResponse(shuttingDown()));
            if (!admitImage()) return done(errorResponse(busy()));
            submitRender(hash, samples, etag,
                         {cloud, params, deadline, version, privately, std::move(done)});
        });
    }
    return Deferred([this, volume, cloud, params, deadline, version = request.version(),
                     privately = hasCredentials(request)](Responder done) {
        if (imageWorkers_.stopped()) return done(errorResponse(shuttingDown()));
        if (!admitImage()) return done(errorResponse(busy()));
        const ImageJob job{cloud, params, deadline, version, privately, std::move(done)};
        if (!settle(volume, job)) waitForBuild(volume, job);
    });
}

bool RenderService::settle(const CatalogueVolume& volume, const ImageJob& job) {
    CloudStatus s;
    try {
        s = clouds_.request(volume, job.cloud, true, CloudQuota::Exempt);
    } catch (...) {  // the build's queue is full, or the volume's file went away
        --admittedImages_;
        job.done(errorResponseOf(std::current_exception()));
        return true;
    }
    if (s.state == CloudStatus::State::Building || s.state == CloudStatus::State::Missing)
        return false;
    if (s.state == CloudStatus::State::Failed) {
        --admittedImages_;
        job.done(errorResponse(buildFailed(volume, job.cloud, s)));
        return true;
    }
    const std::optional<uint64_t> samples = job.params.knownSamples(job.cloud);
    const std::string etag = quoted(hash128Hex(s.hash + "|" + job.params.canonical(samples)));
    if (auto image = images_.find(etag)) {
        ++metrics_.renderCacheHits;
        --admittedImages_;
        job.done(imageResponse(*image, etag, job.version, job.credentialed));
        return true;
    }
    submitRender(s.hash, samples, etag, job);
    return true;
}

void RenderService::waitForBuild(const CatalogueVolume& volume, const ImageJob& job) {
    ++metrics_.renderBuildWaits;
    builds_.add(
        job.deadline, [this, volume, job] { return settle(volume, job); },
        [this, volume, job](BuildWaits::GiveUp why) {
            --admittedImages_;
            if (why == BuildWaits::GiveUp::Stopping) return job.done(errorResponse(shuttingDown()));
            ++metrics_.renderDeadline;
            CloudStatus s;
            try {
                s = clouds_.request(volume, job.cloud, false, CloudQuota::Exempt);
            } catch (...) {
                return job.done(errorResponseOf(std::current_exception()));
            }
            job.done(errorResponse(notReady(
                volume, job.cloud, s, ", longer than the render deadline (--render-deadline)")));
        });
}

void RenderService::submitRender(const std::string& hash, std::optional<uint64_t> samples,
                                 const std::string& etag, const ImageJob& job) {
    auto run = [this, hash, samples, etag, job] {
        --metrics_.rendersQueued;
        Response response;
        try {
            auto image = render(hash, job.params, samples, job.deadline);
            images_.insert(etag, image);
            response = imageResponse(*image, etag, job.version, job.credentialed);
        } catch (...) {
            response = errorResponseOf(std::current_exception());
        }
        --admittedImages_;
        job.done(std::move(response));
    };
    ++metrics_.rendersQueued;
    if (imageWorkers_.trySubmit(run)) return;
    --metrics_.rendersQueued;  // the workers have stopped since the check above
    --admittedImages_;
    job.done(errorResponse(shuttingDown()));
}

StringResponse RenderService::imageResponse(const RenderedImage& image, const std::string& etag,
                                            unsigned version, bool credentialed) const {
    StringResponse res{status::ok, version};
    setImageHeaders(res, etag, &image, credentialed);
    res.body() = image.bytes;
    res.prepare_payload();
    return res;
}

bool RenderService::admitImage() {
    const int limit = std::max(1, limits_.concurrency) + int(limits_.queueLimit);
    int now = admittedImages_.load();
    while (now < limit)
        if (admittedImages_.compare_exchange_weak(now, now + 1)) return true;
    return false;
}

HttpError RenderService::busy() {
    ++metrics_.renderQueueRejected;
    HttpError e(ApiError::Busy, "the render queue is full (" + std::to_string(limits_.concurrency) +
                                    " running, " + std::to_string(limits_.queueLimit) +
                                    " waiting): try again shortly");
    e.retryAfter = 1;
    return e;
}

HttpError RenderService::shuttingDown() {
    HttpError closing(ApiError::ShuttingDown,
                      "the server is shutting down: try again once it is back");
    closing.retryAfter = 5;
    return closing;
}

RenderQueue::Slot RenderService::admit(Clock::time_point deadline) {
    RenderQueue::Refusal why;
    RenderQueue::Slot slot = queue_.acquire(deadline, &why);
    if (why == RenderQueue::Refusal::Deadline) {
        ++metrics_.renderDeadline;
        deadlinePassed(limits_);
    }
    if (why == RenderQueue::Refusal::Closed) throw shuttingDown();
    if (!slot) throw busy();
    return slot;
}

std::shared_ptr<const LoadedCloud> RenderService::loadCloud(const std::string& hash) {
    const auto file = clouds_.find(hash);
    if (!file) {
        HttpError gone(ApiError::NotReady,
                       "the cloud " + hash + " is being checked again: try again shortly");
        gone.retryAfter = 1;
        throw gone;
    }
    try {
        return loaded_.get(hash, file->path);
    } catch (const HttpError&) {
        throw;
    } catch (const Error& e) {
        throw Error(clouds_.forClients(e.what()));
    }
}

std::shared_ptr<const RenderedImage> RenderService::render(const std::string& hash,
                                                           const RenderParams& params,
                                                           std::optional<uint64_t> samples,
                                                           Clock::time_point deadline) {
    // The wait for an image worker counts against the deadline as well.
    if (Clock::now() > deadline) {
        ++metrics_.renderDeadline;
        deadlinePassed(limits_);
    }
    const RenderQueue::Slot slot = admit(deadline);
    const auto start = Clock::now();
    ++metrics_.rendersRunning;
    RenderedImage image;
    try {
        image = renderImage(loadCloud(hash), params, samples, deadline, limits_);
    } catch (const HttpError& e) {
        --metrics_.rendersRunning;
        if (e.code() == ApiError::DeadlineExceeded) ++metrics_.renderDeadline;
        throw;
    } catch (...) {
        --metrics_.rendersRunning;
        throw;
    }
    --metrics_.rendersRunning;
    ++metrics_.rendersDone;
    metrics_.renderMicroseconds += uint64_t(
        std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count());
    return std::make_shared<const RenderedImage>(std::move(image));
}

ProgressiveStart RenderService::startProgressive(const CatalogueVolume& volume,
                                                 const RenderParams& params) {
    const protocol::CloudParams cloud = params.cloud(limits_);
    ProgressiveStart start;
    start.hash = readyCloud(volume, cloud);
    start.samples = params.knownSamples(cloud).value_or(cloud.samples);
    return start;
}

bool RenderService::submitProgressive(std::function<void()> job) {
    if (streamWorkers_.trySubmit(std::move(job))) return true;
    ++metrics_.renderQueueRejected;
    return false;
}

void RenderService::stop() {
    // Renders waiting for a slot or a build give up at once; running ones
    // finish; image requests that come from now on are refused as the queued
    // ones are.
    queue_.close();
    builds_.stop();
    imageWorkers_.stop(JobQueue::Waiting::Run);
    streamWorkers_.stop();
}

}  // namespace mcvr::server
