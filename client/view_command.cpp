#include "client/view_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli/command_options.h"
#include "client/image_window.h"
#include "client/orbit_window.h"
#include "client/received_chunks.h"
#include "client/view_session.h"
#include "core/image/image_io.h"
#include "core/image/image_quantization.h"
#include "core/shading/display_brightness.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/util/progress_bar.h"
#include "core/util/text_file.h"
#include "core/volume_io/header_fields.h"

namespace mcvr::client {
namespace {

void addOptions(ArgParser& args) {
    args.positional("URL",
                    "the volume on a server: http[s]://HOST:PORT/api/v1/volumes/NAME (https:// "
                    "or wss:// over TLS)");
    addMethodOptions(args);
    // The server maps the volume's values; --window is this client's display.
    addDensityOptions(args, "density-window");
    addViewOptions(args);
    addBrightnessOption(args);
    args.options({
        {"mode", "xray|shaded|depth",
         "what the image shows: X-ray, shaded by the default lights (from the cloud with "
         "normals), or depth-cued; as render --mode",
         "xray"},
        {"out", "DIR", "folder for the frames, final.png, final.exr and session.json", "view"},
        {"samples", "N|auto",
         "stop after N samples; auto = Eq. 17's count for one gray level at this size ((D/F)^2 "
         "of it for a residual cloud)",
         "auto"},
        {"target-error", "GRAY",
         "stop once the image's RMS error is at most GRAY gray levels (Eq. 17 scaled, and "
         "the image's own estimate)"},
        {"cloud-samples", "N",
         "size of the cloud to stream from (the server's default cloud, shared by every "
         "client, unless told otherwise)",
         "16M"},
        {"residual", "K|auto|0",
         "stream the residual cloud of coarse factor K (2, 4 or 8; X-ray, tent kernel): the "
         "coarse grid first, whose exact image is the first frame, then signed samples of "
         "the rest, which need (D/F)^2 of the samples for the same error; auto (the default "
         "for X-ray views of tent-kernel clouds): whichever K or the plain cloud the server "
         "measures to need the fewest bytes for --size; 0: the plain cloud"},
        {"interval", "MS", "aim for one frame this often", "250"},
        {"token-file", "FILE",
         "a file holding the bearer token of a volume the server guards (serve --tokens); "
         "without it, the MCVR_TOKEN environment variable is used when set"},
        {"ca-file", "FILE",
         "for an https:// URL: the CA certificates (PEM) the server's certificate must chain "
         "to, instead of the system's store"},
    });
    args.flag("window",
              "show the image in a window as it refines (title: samples and estimated error); "
              "the window stays until it is closed");
    args.options({
        {"window-screenshot", "FILE.png",
         "with --window: write the window's final pixels, read back from its framebuffer, "
         "to FILE and close it"},
        {"window-frame-ms", "MS",
         "with --window: the time a frame may take while the view is dragged (the "
         "prefix drawn is sized to it)",
         "30"},
    });
}

// With --window-screenshot, writes the window's pixels and returns true.
bool tookScreenshot(const ArgParser& args, ImageWindow& window, ImageSize size) {
    const auto file = args.find("window-screenshot");
    if (file) writeImage8(*file, window.screenshot(), size, 3);
    return file.has_value();
}

void finishOrbit(const ArgParser& args, ImageWindow& window, OrbitWindow& orbit, ImageSize size) {
    if (tookScreenshot(args, window, size)) return;
    std::fprintf(stderr, "note: drag to turn the view; close the window to exit\n");
    orbit.untilClosed();
}

protocol::StopRule stopRule(const ArgParser& args, const ViewSettings& v) {
    const bool target = args.has("target-error");
    if (target && args.get("samples") != "auto")
        throw ArgumentError("give --samples N or --target-error GRAY, not both");
    if (args.get("samples") != "auto")
        return protocol::SampleCountStop{parseCount(args.get("samples"), "--samples")};
    const double gray = target ? parseNumber(args.get("target-error"), "--target-error") : 1.0;
    if (!(gray >= protocol::kMinTargetErrorGray && gray <= protocol::kMaxTargetErrorGray))
        throw ArgumentError("--target-error " + args.get("target-error") +
                            ": expected gray levels in [0.001, 256]");
    // Eq. 17 at the brightness asked for, else 1/16 in every mode, as
    // `render --samples auto` counts.
    const double brightness = args.has("brightness") ? v.brightness : kDefaultBrightness;
    return protocol::TargetErrorStop{gray, v.size.width, v.size.height, brightness};
}

// The token from --token-file (its first line, without surrounding spaces),
// else MCVR_TOKEN, else none. A file rather than an option's value keeps the
// token out of the process list and the shell's history.
std::string bearerToken(const ArgParser& args) {
    const auto file = args.find("token-file");
    if (!file) {
        const char* env = std::getenv("MCVR_TOKEN");
        return env ? header::trim(env) : "";
    }
    std::ifstream in(*file);
    std::string line;
    if (!in || !std::getline(in, line))
        throw ArgumentError("--token-file " + *file +
                            ": cannot read the token (does the file exist and is it readable?)");
    const std::string token = header::trim(line);
    if (token.empty())
        throw ArgumentError("--token-file " + *file + ": the first line holds no token");
    return token;
}

// --residual K|auto|0, in the words the server's cloud query uses for it.
// Without it, X-ray views of clouds a residual cloud can stand for ask for
// auto: the server streams the plain cloud where that is cheaper.
int residualFactor(const ArgParser& args, const protocol::CloudParams& cloud, RenderMode mode) {
    const auto text = args.find("residual");
    if (!text) {
        protocol::CloudParams automatic = cloud;
        automatic.residual = protocol::CloudParams::kAutoResidual;
        const bool fits =
            mode == RenderMode::XRay && protocol::residualParamsProblem(automatic).empty();
        return fits ? automatic.residual : 0;
    }
    if (*text == "0") return 0;
    if (mode != RenderMode::XRay)
        throw ArgumentError("--residual makes X-ray images only (its coarse part would need the " +
                            renderModeName(mode) +
                            " weights applied exactly): drop --residual for --mode " +
                            args.get("mode"));
    protocol::CloudParams residual = cloud;
    residual.residual = protocol::parseResidual(*text, "--residual");
    if (const std::string problem = protocol::residualParamsProblem(residual); !problem.empty())
        throw ArgumentError("--residual " + *text + ": " + problem);
    return residual.residual;
}

StreamRequest streamRequest(const ArgParser& args, const ViewSettings& view) {
    StreamRequest r;
    r.url = StreamUrl::parse(args.positionalValue(0));
    r.token = bearerToken(args);
    if (auto ca = args.find("ca-file")) {
        if (!r.url.secure)
            throw ArgumentError("--ca-file is for https:// and wss:// URLs; " +
                                args.positionalValue(0) + " is plain");
        r.caFile = *ca;
    }
    PreprocessOptions o;
    methodOptions(args, o);
    r.cloud.volume = r.url.volume;
    r.cloud.method = o.method;
    r.cloud.kernel = o.kernel;
    r.cloud.seed = o.seed;
    r.cloud.samples = parseCount(args.get("cloud-samples"), "--cloud-samples");
    r.cloud.density = densityOptions(args, "density-window");
    r.cloud.normals = view.mode == RenderMode::Shaded;
    // Positions no finer than this view needs (a quarter of its finest pixel).
    r.cloud.image = ImageTarget{view.size.width, view.size.height, std::max(1.0, view.view.zoom)};
    r.cloud.residual = residualFactor(args, r.cloud, view.mode);
    r.stop = stopRule(args, view);
    if (args.has("target-error"))
        r.targetErrorGray = std::get<protocol::TargetErrorStop>(r.stop).grayLevels;
    r.targetIntervalMs = parseNumber(args.get("interval"), "--interval");
    if (!(r.targetIntervalMs >= protocol::kMinTargetIntervalMs &&
          r.targetIntervalMs <= protocol::kMaxTargetIntervalMs))
        throw ArgumentError("--interval " + args.get("interval") +
                            ": expected milliseconds in [10, 60000]");
    return r;
}

// "1.2M samples  34.5 MB/s  0.87 gray RMS  ~3 s left".
std::string progressNote(const StreamStatus& s) {
    if (s.phase != "streaming") return s.phase;
    const double rate = s.seconds > 0 ? double(s.samples) / s.seconds : 0.0;
    const uint64_t left = s.endSample > s.samples ? s.endSample - s.samples : 0;
    char text[160];
    std::snprintf(text, sizeof text, "%s samples  %.1f MB/s  %.2f gray RMS  ~%.0f s left",
                  formatCount(s.samples).c_str(), s.seconds > 0 ? s.bytes / s.seconds / 1e6 : 0.0,
                  s.rmsGray, rate > 0 ? double(left) / rate : 0.0);
    return text;
}

// The samples the stopping rule asks of the cloud streamed: a residual
// cloud's budget is its residual's (protocol's sampleBudget).
uint64_t streamBudget(const StreamRequest& r, const SessionResult& s) {
    return s.header ? protocol::sampleBudget(r.stop, *s.header) : protocol::sampleBudget(r.stop);
}

void writeSession(const ArgParser& args, const StreamRequest& r, const ViewSettings& v,
                  const SessionResult& s, double rms, const OrbitWindow* orbit) {
    nlohmann::ordered_json j = {{"cloud", s.cloud},
                                {"samples", s.samples},
                                {"bytes", s.bytes},
                                {"seconds", s.seconds},
                                {"frames", s.frames},
                                {"reconnects", s.reconnects},
                                {"reason", protocol::reasonName(s.reason)},
                                {"estimated_rms_gray", rms},
                                {"first_frame_seconds", s.firstFrameSeconds},
                                {"budget", streamBudget(r, s)},
                                {"url", args.positionalValue(0)},
                                {"volume", r.cloud.volume},
                                {"method", methodName(r.cloud.method)},
                                {"kernel", kernelName(r.cloud.kernel)},
                                {"seed", r.cloud.seed},
                                {"width", v.size.width},
                                {"height", v.size.height},
                                {"brightness", v.brightness},
                                {"mode", renderModeName(v.mode)}};
    if (!r.cloud.density.isIdentity()) j["density"] = r.cloud.density.describe();
    if (r.cloud.residual) {
        // The factor the server sent, 0 when residual=auto chose a plain cloud.
        const auto& h = s.header;
        j["residual"] = h && h->residual ? h->residual->factor : 0;
        if (r.cloud.residual == protocol::CloudParams::kAutoResidual) j["residual_asked"] = "auto";
        j["coarse_bytes"] = s.coarseBytes;
        j["preview_bytes"] = s.previewBytes;
    }
    // The window's view, which drags may have turned away from the one the
    // files are of, and what the drags drew.
    if (orbit)
        j["window"] = {{"azimuth", orbit->view().azimuthDeg},
                       {"elevation", orbit->view().elevationDeg},
                       {"samples", orbit->samples()},
                       {"drag_frames", orbit->drags().frames},
                       {"drag_fewest_samples", orbit->drags().fewestSamples},
                       {"drag_held_samples", orbit->drags().heldAtFewest},
                       {"drag_slowest_ms", 1000.0 * orbit->drags().slowestSeconds},
                       {"drag_mean_ms", 1000.0 * orbit->drags().totalSeconds /
                                            double(std::max<uint64_t>(1, orbit->drags().frames))}};
    writeTextFile(v.outDir / "session.json", j.dump(2) + "\n");
    std::string csv = "frame,seconds,samples,bytes\n";
    for (size_t i = 0; i < s.arrivals.size(); ++i)
        csv += std::to_string(i) + "," + std::to_string(s.arrivals[i].seconds) + "," +
               std::to_string(s.arrivals[i].samples) + "," + std::to_string(s.arrivals[i].bytes) +
               "\n";
    writeTextFile(v.outDir / "stream.csv", csv);
}

ViewSettings viewSettings(const ArgParser& args) {
    ViewSettings view;
    view.size = sizeOption(args);
    view.view = viewOptions(args);
    view.mode = parseRenderMode(args.get("mode"));
    view.scene = defaultScene(view.mode);
    // As render: a weighted image's default brightness is 1/16 over its mean weight.
    view.brightness =
        args.has("brightness") ? brightnessOption(args) : defaultBrightness(view.mode, view.scene);
    view.outDir = args.get("out");
    return view;
}

double frameSeconds(const ArgParser& args) {
    const double frameMs = parseNumber(args.get("window-frame-ms"), "--window-frame-ms");
    if (!(frameMs > 0.0 && frameMs <= 1000.0))
        throw ArgumentError("--window-frame-ms " + args.get("window-frame-ms") +
                            ": expected milliseconds in (0, 1000]");
    return frameMs / 1000.0;
}

// The stream into `image`, with a progress line; on the window's thread
// of its own when there is a window, which draws from `received`.
SessionResult streamWithProgress(const StreamRequest& request, ProgressiveView& image,
                                 ReceivedChunks& received, OrbitWindow* orbit) {
    ProgressBar bar("stream");
    ViewSession session(
        request, image,
        [&](const StreamStatus& s) {
            const double f = s.phase == "streaming" && s.endSample > 0
                                 ? double(s.samples) / double(s.endSample)
                                 : s.phaseFraction;
            bar.update(f, progressNote(s));
        },
        [&](const std::string& note) {
            bar.finish();
            std::fprintf(stderr, "note: %s\n", note.c_str());
        });
    if (orbit) session.keepChunks(received);
    const SessionResult result = orbit ? orbit->stream(session) : session.run();
    bar.finish();
    return result;
}

void printResult(const SessionResult& result, const StreamRequest& request, double rms,
                 const std::filesystem::path& outDir) {
    std::printf("cloud        %s\n", result.cloud.c_str());
    std::printf("samples      %llu (%s)\n", (unsigned long long)result.samples,
                std::string(protocol::reasonName(result.reason)).c_str());
    std::printf("rms error    %.3f gray levels (estimated)\n", rms);
    std::printf("received     %.1f MB in %.2f s (%.1f MB/s), %llu frames, %d reconnects\n",
                result.bytes / 1e6, result.seconds,
                result.seconds > 0 ? result.bytes / result.seconds / 1e6 : 0.0,
                (unsigned long long)result.frames, result.reconnects);
    if (const auto& h = result.header; h && h->residual)
        std::printf("residual     K = %d, D/F = %.3f, coarse grid %.2f MB of the bytes received\n",
                    h->residual->factor, h->residual->residualMass() / h->residual->densityMass,
                    result.coarseBytes / 1e6);
    std::printf("images       %s/final.png, final.exr, frame_*.png\n", outDir.c_str());
    const uint64_t budget = streamBudget(request, result);
    if (result.reason == protocol::DoneReason::EndOfCloud && result.samples < budget)
        std::fprintf(stderr,
                     "warning: the cloud ended at %llu samples, fewer than the %llu the stopping "
                     "rule asks for; ask for a larger cloud with --cloud-samples\n",
                     (unsigned long long)result.samples, (unsigned long long)budget);
}

}  // namespace

int runView(int argc, char** argv) {
    ArgParser args(
        "mcvr-client view http://HOST:PORT/api/v1/volumes/NAME [options]",
        "Streams the volume's point cloud from an mcvr server over a WebSocket and refines its\n"
        "image (X-ray, shaded or depth-cued) as the samples arrive: frames at each doubling of the "
        "sample count, then\n"
        "DIR/final.png, DIR/final.exr, DIR/session.json and DIR/stream.csv (when each frame\n"
        "arrived). Stops when the image needs no more samples (Eq. 17 for its size and\n"
        "brightness, or --target-error); resumes a dropped connection from the last whole chunk.");
    addOptions(args);
    if (!args.parse(argc, argv)) return 0;
    const ViewSettings view = viewSettings(args);
    const StreamRequest request = streamRequest(args, view);
    if (args.has("window-screenshot") && !args.has("window"))
        throw ArgumentError("--window-screenshot needs --window");

    ProgressiveView image(view);
    // Opened before the stream, so that a missing display fails at once.
    const std::unique_ptr<ImageWindow> window =
        args.has("window") ? openImageWindow(view.size, "mcvr-client  " + request.cloud.volume)
                           : nullptr;
    // A window turns with drags: the stream then runs on a thread of its
    // own, keeping its chunks for the window to draw other views from.
    ReceivedChunks received;
    std::optional<OrbitWindow> orbit;
    const double frameBudget = frameSeconds(args);
    if (window) orbit.emplace(*window, received, view, frameBudget, request.cloud.volume);
    const SessionResult result =
        streamWithProgress(request, image, received, orbit ? &*orbit : nullptr);
    image.writeFinal();
    const double rms = image.estimatedRmsGray();
    if (orbit) {
        // At rest, a shaded or depth-cued window shows the one-pass image
        // that final.png is, at its own view; `image` no longer changes.
        orbit->complete([&image](const ViewParams& at) { return image.weightedImage(at); });
    }
    writeSession(args, request, view, result, rms, orbit ? &*orbit : nullptr);
    printResult(result, request, rms, view.outDir);
    if (orbit) {
        std::fprintf(stderr, "note: window at azimuth %g, elevation %g, %llu samples\n",
                     orbit->view().azimuthDeg, orbit->view().elevationDeg,
                     (unsigned long long)orbit->samples());
        finishOrbit(args, *window, *orbit, view.size);
    }
    return 0;
}

}  // namespace mcvr::client
