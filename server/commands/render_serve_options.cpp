#include "server/commands/render_serve_options.h"

#include <cmath>

#include "core/util/error.h"
#include "core/util/parse.h"
#include "protocol/cloud_params.h"

namespace mcvr {

void addRenderServeOptions(ArgParser& args) {
    args.options({
        {"render-max-pixels", "N", "largest image (width x height) a render may ask for", "4M"},
        {"render-cloud-samples", "N",
         "samples of the cloud images are drawn from; also the most one render uses", "16M"},
        {"render-concurrency", "N", "renders run at once", "2"},
        {"render-queue", "N", "renders waiting for a slot (503 beyond)", "8"},
        {"render-deadline", "SEC", "time a render request may take (503 beyond)", "10"},
        {"render-frame-interval", "MS", "time between the frames of a progressive stream, at least",
         "250"},
        {"render-residual", "K|auto|0",
         "the cloud of X-ray images that name none (IIIF's too): a residual cloud of coarse "
         "factor K, auto (residual or plain, whichever is cheaper), or 0 (plain)",
         "0"},
        {"image-cache", "BYTES", "memory for rendered images kept for identical requests", "64M"},
        {"tokens", "FILE.json", "bearer tokens per volume (server/README.md)"},
        {"url-key", "FILE",
         "key of guarded volumes' signed URLs, 32+ random bytes (replicas share it); default: a "
         "random key, whose URLs die with the process"},
        {"url-lifetime", "SEC", "how long a guarded volume's signed URL opens it", "3600"},
    });
}

server::RenderLimits renderServeOptions(const ArgParser& args) {
    server::RenderLimits r;
    r.maxPixels = int64_t(parseCount(args.get("render-max-pixels"), "--render-max-pixels"));
    if (r.maxPixels < 1) throw ArgumentError("--render-max-pixels must be at least 1");
    r.cloudSamples = parseCount(args.get("render-cloud-samples"), "--render-cloud-samples");
    if (r.cloudSamples < 1) throw ArgumentError("--render-cloud-samples must be at least 1");
    r.concurrency =
        int(parseInteger(args.get("render-concurrency"), "--render-concurrency", 1, 256));
    r.queueLimit = size_t(parseInteger(args.get("render-queue"), "--render-queue", 0, 1 << 16));
    const double deadline = parseNumber(args.get("render-deadline"), "--render-deadline");
    if (!(deadline > 0.0) || deadline > 3600.0)
        throw ArgumentError("--render-deadline: " + args.get("render-deadline") +
                            " seconds; expected a time in (0, 3600]");
    r.deadline = std::chrono::milliseconds(int64_t(std::ceil(deadline * 1000.0)));
    r.frameInterval = std::chrono::milliseconds(
        parseInteger(args.get("render-frame-interval"), "--render-frame-interval", 1, 60000));
    r.residual = protocol::parseResidualOrPlain(args.get("render-residual"), "--render-residual");
    r.imageCacheBytes = size_t(parseCount(args.get("image-cache"), "--image-cache"));
    if (auto tokens = args.find("tokens")) r.tokensFile = *tokens;
    if (auto key = args.find("url-key")) r.urlKeyFile = *key;
    r.urlLifetime = std::chrono::seconds(
        parseInteger(args.get("url-lifetime"), "--url-lifetime", 1, 7 * 24 * 3600));
    return r;
}

}  // namespace mcvr
