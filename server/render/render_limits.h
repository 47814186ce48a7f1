#pragma once
// The limits of the image endpoints (/api/v1/volumes/{name}/render and the
// IIIF routes): how large an image, how many samples, how many renders at
// once and in line, how long one may take, and the memory the caches of
// rendered images and loaded clouds may hold.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>

namespace mcvr::server {

struct RenderLimits {
    int64_t maxPixels = int64_t(4) << 20;  ///< width * height of one image (2048 x 2048)
    /// The samples of the cloud renders draw from (a prefix of it is the
    /// image's sample set): also the most one render may use. The default
    /// is the cloud route's, so thin and point-streaming clients share it.
    uint64_t cloudSamples = uint64_t(1) << 24;
    int concurrency = 2;    ///< renders running at once (each already uses every core)
    size_t queueLimit = 8;  ///< renders waiting for a slot; more get 503
    /// Time a render request may take from its arrival: waiting for a slot,
    /// loading the cloud and projecting it. Past it the answer is 503.
    std::chrono::milliseconds deadline{std::chrono::seconds(10)};
    size_t imageCacheBytes = size_t(64) << 20;  ///< encoded images kept for identical requests
    size_t loadedClouds = 2;           ///< clouds kept in memory (6 B a sample, +2 normals)
    std::filesystem::path tokensFile;  ///< per-volume bearer tokens; empty for none
    /// The key of guarded volumes' signed URLs (32+ bytes); empty: a random
    /// one, whose URLs die with the process.
    std::filesystem::path urlKeyFile;
    std::chrono::seconds urlLifetime{3600};  ///< how long a signed URL opens (0: not at all)
    /// The frame interval a progressive stream aims for; a connection that
    /// takes longer to deliver one frame gets frames that far apart.
    std::chrono::milliseconds frameInterval{250};
    int iiifSize = 1024;  ///< width and height of the full image of an IIIF view (info.json)
    /// The cloud of X-ray images that name none (`residual=` absent, IIIF):
    /// 0 the plain cloud, K = 2, 4, 8 or protocol::CloudParams::kAutoResidual
    /// a residual one (--render-residual).
    int residual = 0;
};

}  // namespace mcvr::server
