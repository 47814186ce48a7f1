// Bytes on the wire to a measured error: a server on loopback streams a
// volume's residual cloud and its plain cloud to the client library, and
// after every frame the client's image is compared with the exact reference
// (the numerical integrator of core/reference). Prints, for each cloud, the
// bytes and samples at which the measured RMS error first fell to the target,
// or the least error the whole cloud reached and its bytes.
//
//   bench_residual_bytes [--data data] [--volume engine] [--size 512x512]
//                        [--azimuth 30] [--elevation 20] [--residual 2]
//                        [--target 1] [--cloud-samples 16M]

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>

#include "cli/command_options.h"
#include "client/view_session.h"
#include "core/image/image_metrics.h"
#include "core/reference/reference_image.h"
#include "core/util/arg_parser.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/volume_io/open_volume.h"
#include "protocol/cloud_params.h"
#include "server/app/http_server.h"

namespace mcvr {
namespace {

using Clock = std::chrono::steady_clock;

struct Reached {
    uint64_t bytes = 0, samples = 0;
    double rms = std::numeric_limits<double>::infinity();
    bool met = false;
};

struct Bench {
    std::string url;
    client::ViewSettings view;
    std::vector<double> reference;
    double target = 1.0;
    uint64_t cloudSamples = 0;
    std::filesystem::path scratch;
};

// The measured error of the view's image now (infinite before any image).
double measuredRms(const client::ProgressiveView& view, const Bench& b) {
    if (const ResidualFilm* film = view.residualFilm())
        return rmsDifferenceGray(film->intensity(), b.reference, b.view.size, b.view.brightness);
    if (view.samples() == 0) return std::numeric_limits<double>::infinity();
    return rmsDifferenceGray(view.accumulator().intensity(), b.reference, b.view.size,
                             b.view.brightness);
}

// Thrown from the status callback to end a stream once the target is met.
struct TargetMet {};

client::StreamRequest request(const Bench& b, int residual, uint64_t samples) {
    client::StreamRequest r;
    r.url = client::StreamUrl::parse(b.url);
    r.cloud.volume = r.url.volume;
    r.cloud.samples = b.cloudSamples;
    r.cloud.residual = residual;
    r.cloud.image = ImageTarget{b.view.size.width, b.view.size.height, 1.0};
    r.stop = protocol::SampleCountStop{samples};
    r.timeout = std::chrono::seconds(600);
    return r;
}

client::ViewSettings settings(const Bench& b, const std::string& name) {
    client::ViewSettings v = b.view;
    v.outDir = b.scratch / name;
    return v;
}

// The plain cloud in frames of about two chunks, measured after each.
Reached streamPlain(const Bench& b) {
    client::StreamRequest r = request(b, 0, protocol::kMaxSamples);
    r.maxFrameBytes = 64u << 10;
    client::ProgressiveView view(settings(b, "plain"));
    Reached best;
    client::ViewSession session(r, view, [&](const client::StreamStatus& s) {
        if (s.phase != "streaming" || s.bytes == 0 || s.samples == best.samples) return;
        const double rms = measuredRms(view, b);
        if (rms < best.rms) best = {s.bytes, s.samples, rms, rms <= b.target};
        if (best.met) throw TargetMet{};
    });
    try {
        session.run();
    } catch (const TargetMet&) {
    }
    return best;
}

// One residual stream of the first `samples` (to a whole chunk): its coarse
// frame cannot be split, so each prefix is a stream of its own.
Reached streamResidual(const Bench& b, int k, uint64_t samples) {
    client::ProgressiveView view(settings(b, "residual"));
    const client::SessionResult r = client::ViewSession(request(b, k, samples), view).run();
    const double rms = measuredRms(view, b);
    return {r.bytes, r.samples, rms, rms <= b.target};
}

// The shortest prefix that meets the target: doublings, then bisection to
// a chunk of the largest size.
Reached searchResidual(const Bench& b, int k) {
    uint64_t lo = 0;
    Reached at = streamResidual(b, k, 1 << 16);
    while (!at.met && at.samples < b.cloudSamples) {
        lo = at.samples;
        at = streamResidual(b, k, 2 * at.samples);
    }
    Reached best = at;
    while (best.met && best.samples - lo > (1u << 14)) {
        const Reached mid = streamResidual(b, k, lo + (best.samples - lo) / 2);
        if (mid.samples >= best.samples) break;  // the same whole chunk
        if (mid.met)
            best = mid;
        else
            lo = mid.samples;
    }
    return best;
}

void print(const char* name, const Reached& r, double target) {
    if (r.met)
        std::printf("%-10s %.2f MB, %llu samples to %.3f gray measured (target %g)\n", name,
                    r.bytes / 1e6, (unsigned long long)r.samples, r.rms, target);
    else
        std::printf("%-10s never reached %g gray: %.3f gray at best, after %.2f MB, %llu samples\n",
                    name, target, r.rms, r.bytes / 1e6, (unsigned long long)r.samples);
}

int run(int argc, char** argv) {
    ArgParser args("bench_residual_bytes [options]",
                   "Bytes on the wire until the streamed image's measured RMS error against the "
                   "exact reference is at most --target gray levels, for a residual cloud and the "
                   "plain one.");
    addViewOptions(args, "512x512", "30", "20");
    args.options(
        {{"data", "DIR", "folder of volumes to serve", "data"},
         {"volume", "NAME", "the volume streamed", "engine"},
         {"residual", "K", "coarse factor of the residual cloud", "2"},
         {"target", "GRAY", "measured RMS error to reach", "1"},
         {"cloud-samples", "N", "samples of each cloud", "16M"},
         {"cache", "DIR", "the server's cloud cache (kept between runs)", "bench-residual-cache"}});
    if (!args.parse(argc, argv)) return 0;
    Bench b;
    b.view.size = sizeOption(args);
    b.view.view = viewOptions(args);
    b.target = parseNumber(args.get("target"), "--target");
    b.cloudSamples = parseCount(args.get("cloud-samples"), "--cloud-samples");
    const int k = protocol::parseResidual(args.get("residual"), "--residual");
    if (k == protocol::CloudParams::kAutoResidual)
        throw ArgumentError("--residual auto: give the factor K to measure (2, 4 or 8)");
    const std::filesystem::path cache = args.get("cache");
    b.scratch = cache / "views";

    const auto start = Clock::now();
    const auto volume = readAll(
        *openVolume(std::filesystem::path(args.get("data")) / (args.get("volume") + ".nhdr")));
    b.reference =
        referenceImage(*volume, KernelType::Tent, Camera(volume->info(), b.view.view, b.view.size))
            .intensity;
    std::printf("reference  %.1f s\n", std::chrono::duration<double>(Clock::now() - start).count());

    server::ServerConfig config;
    config.dataDir = args.get("data");
    config.cacheDir = cache;
    config.port = 0;
    server::ServerLog log([](const std::string&) {});
    server::HttpServer server(config, log);
    server.start();
    b.url = "http://127.0.0.1:" + std::to_string(server.port()) + "/api/v1/volumes/" +
            args.get("volume");
    print(("K = " + std::to_string(k)).c_str(), searchResidual(b, k), b.target);
    print("plain", streamPlain(b), b.target);
    server.stop();
    return 0;
}

}  // namespace
}  // namespace mcvr

int main(int argc, char** argv) {
    try {
        return mcvr::run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
