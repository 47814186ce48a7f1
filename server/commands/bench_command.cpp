// mcvr-server bench VOLUME: end-to-end figures measured in one run. The
// volume is read once; then in-memory preprocessing and rendering of the
// whole cloud (X-ray, shaded or depth-cued, orthographic and perspective)
// are each repeated and their medians reported, beside the bare projection
// loop on the same points and the shared anchors' bare scatter loops when
// they are there, so that the ratios between them are visible (a shared
// machine is noisy; ratios measured in one run are not). Rounds alternate
// the anchors and the renders.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "cli/command_options.h"
#include "core/cloud/chunk_codec.h"
#include "core/render/accumulator.h"
#include "core/render/bare_loop.h"
#include "core/render/pixel_map.h"
#include "core/render/scatter_anchors.h"
#include "core/render/weighted_accumulator.h"
#include "core/shading/display_brightness.h"
#include "core/shading/normal_pass.h"
#include "core/shading/render_mode.h"
#include "core/shading/shading_table.h"
#include "core/util/parallel.h"
#include "core/util/parse.h"
#include "core/util/resource_usage.h"
#include "server/commands/commands.h"

namespace mcvr {
namespace {

using Clock = std::chrono::steady_clock;

// Every chunk of a cloud encoded as a file stores it.
struct SetCodedChunks {
    std::vector<std::vector<uint8_t>> chunks;
    std::vector<ChunkBytes> refs;
    uint64_t bytes = 0;

    explicit SetCodedChunks(const PointCloud& cloud) {
        const CloudHeader& h = cloud.header();
        for (uint64_t c = 0; c < chunkCount(h); ++c) {
            chunks.push_back(
                encodeChunk(h, cloud, firstSampleOfChunk(h, c), chunkSampleCount(h, c)));
            bytes += chunks.back().size();
        }
        for (size_t c = 0; c < chunks.size(); ++c) refs.push_back({chunks[c], c});
    }
};

template <class F>
double medianSeconds(int repeat, F&& f) {
    std::vector<double> t;
    for (int r = 0; r < repeat; ++r) {
        const auto start = Clock::now();
        f();
        t.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

// The mode's render of the whole cloud into an image that is reset and
// reused, as a client does frame after frame.
std::function<void()> renderOnce(const PointCloud& cloud, const Camera& camera, RenderMode mode,
                                 const ShadingTable* table) {
    if (mode == RenderMode::XRay) {
        auto acc = std::make_shared<Accumulator>(camera.size());
        return [acc, &cloud, camera] {
            acc->reset();
            acc->add(cloud.header(), cloud.positions(), camera);
        };
    }
    auto acc = std::make_shared<WeightedAccumulator>(camera.size(), renderModeChannels(mode));
    const SampleWeighting weighting{table, defaultScene(mode).depthCue};
    const auto normals = table ? cloud.attribute(*cloud.findAttribute(kNormalAttribute))
                               : std::span<const uint8_t>();
    return [acc, &cloud, camera, weighting, normals] {
        acc->reset();
        acc->add(cloud.header(), cloud.positions(), normals, camera, weighting);
    };
}

// The bare scatter loop of the shared anchors that the mode is held to.
std::string anchorVariant(RenderMode mode) {
    return mode == RenderMode::Shaded ? "d shaded u16+oct" : "b xray u16 xyz";
}

// Medians over the rounds of one figure, and of its ratio to the anchor.
struct Figure {
    std::vector<double> seconds, toAnchor;
    double hz() const { return 1.0 / median(seconds); }
};

}  // namespace

int runBench(int argc, char** argv) {
    ArgParser args(
        "mcvr-server bench VOLUME [options]",
        "Reads the volume once, then reports medians over the repeats of in-memory\n"
        "preprocessing time and of rendering the whole cloud in the mode, orthographic and\n"
        "perspective (at the same scale in the plane of the origin); in X-ray mode also of\n"
        "decoding the same samples set-coded (1/4 voxel, 64K chunks) straight into the image\n"
        "and of the bare loop that projects the same 6-byte points into a 32-bit image. Where\n"
        "the shared anchors are (../shared/anchors from the working directory, or --anchors),\n"
        "each round runs them first and the figures are given as fractions of their bare\n"
        "scatter loop on as many threads.");
    args.positional("VOLUME", "a volume (see preprocess --help)");
    args.option("samples", "N", "samples per cloud", "16M");
    addViewOptions(args, "512x512", "30", "20");
    args.option("mode", "xray|shaded|depth",
                "what to render (shaded: default lights, depth: linear cue)", "xray");
    args.option("repeat", "N", "repetitions of each measurement", "15");
    args.option("rounds", "N", "rounds of anchors then renders; medians over them", "1");
    args.option("anchors", "DIR", "folder of the anchors' run.sh", "../shared/anchors");
    args.option("anchor-repeat", "N", "repetitions the anchors take", "5");
    args.flag("no-anchors", "do not run the anchors");
    args.flag("json", "print one JSON object instead of a table");
    addSamplingOptions(args);
    addVolumeOptions(args);
    if (!args.parse(argc, argv)) return 0;

    const int repeat = int(parseInteger(args.get("repeat"), "--repeat", 1, 1000));
    const int rounds = int(parseInteger(args.get("rounds"), "--rounds", 1, 100));
    const int anchorRepeat =
        int(parseInteger(args.get("anchor-repeat"), "--anchor-repeat", 1, 100));
    const RenderMode mode = parseRenderMode(args.get("mode"));
    const ImageSize size = sizeOption(args);
    auto file = openVolume(args.positionalValue(0), volumeOptions(args));
    auto volume = readAll(*file);
    file.reset();
    PreprocessOptions options = samplingOptions(args, parseCount(args.get("samples"), "--samples"));
    options.slabBytes = size_t(volume->info().voxelCount()) * 16 + (size_t(1) << 20);

    std::optional<PointCloud> cloud;
    const double preprocessSeconds = medianSeconds(repeat, [&] {
        cloud.reset();
        cloud.emplace(preprocess(*volume, options));
    });
    std::optional<ShadingTable> table;
    if (mode == RenderMode::Shaded) {
        addNormals(*cloud, *volume);
        table.emplace(defaultScene(mode));
    }
    const ViewParams view = viewOptions(args);
    const Camera camera(volume->info(), view, size);
    // The other projection at the same scale in the plane of the origin, so
    // that both cover the same pixels.
    ViewParams otherView = view;
    otherView.perspective = !view.perspective;
    if (otherView.perspective)
        otherView.fovDeg = 2.0 * std::atan(1.0 / view.distance) * 180.0 / M_PI;
    const Camera other(volume->info(), otherView, size);
    const auto render = renderOnce(*cloud, camera, mode, table ? &*table : nullptr);
    const auto renderOther = renderOnce(*cloud, other, mode, table ? &*table : nullptr);
    // The same samples set-coded at a quarter voxel in 64K chunks, decoded
    // straight into the image as a streaming client can: beside the render
    // of the 16-bit positions above.
    std::optional<PointCloud> setCloud;
    std::optional<SetCodedChunks> set;
    std::optional<ChunkDecoder> decoder;
    Accumulator setImage(size);
    if (mode == RenderMode::XRay) {
        PreprocessOptions setOptions = options;
        setOptions.coding = ChunkCoding::Set;
        setCloud.emplace(preprocess(*volume, setOptions));
        set.emplace(*setCloud);
        decoder.emplace(setCloud->header());
    }
    const bool bare =
        mode == RenderMode::XRay && cloud->header().positions == PositionEncoding::UNorm16;
    const PixelMap map = PixelMap::forPositions(cloud->header(), PositionEncoding::UNorm16, camera);
    std::vector<uint32_t> bareImage;
    BareProjectionLoop bareLoopRun;

    const std::filesystem::path script = std::filesystem::path(args.get("anchors")) / "run.sh";
    const bool anchors = !args.has("no-anchors") && std::filesystem::exists(script);
    const std::string variant = anchorVariant(mode);
    // The anchors time 256^2 and 512^2 only; other sizes are held to 512^2.
    const int anchorSide = size.width == size.height && size.width <= 512 ? size.width : 512;
    Figure main, alternate, setCoded, bareLoop;
    std::vector<double> anchorHz;
    for (int round = 0; round < rounds; ++round) {
        double anchor = 0.0;
        if (anchors)
            if (auto f = findAnchor(runAnchors(script, anchorRepeat), variant, anchorSide,
                                    workerCount()))
                anchor = f->medianHz;
        if (anchor > 0.0) anchorHz.push_back(anchor);
        auto time = [&](Figure& figure, auto&& f) {
            figure.seconds.push_back(medianSeconds(repeat, f));
            if (anchor > 0.0) figure.toAnchor.push_back(1.0 / figure.seconds.back() / anchor);
        };
        time(main, render);
        time(alternate, renderOther);
        if (set)
            time(setCoded, [&] {
                setImage.reset();
                setImage.addChunks(*decoder, set->refs, camera);
            });
        if (bare)
            time(bareLoop, [&] {
                bareLoopRun.run(cloud->positions().unorm16, cloud->size(), map, size, bareImage);
            });
    }

    nlohmann::json r;
    r["volume"] = volume->info().name;
    r["method"] = methodName(options.method);
    r["kernel"] = kernelName(options.kernel);
    r["mode"] = renderModeName(mode);
    r["samples"] = cloud->size();
    r["width"] = size.width;
    r["height"] = size.height;
    r["perspective"] = view.perspective;
    r["repeat"] = repeat;
    r["rounds"] = rounds;
    r["threads"] = workerCount();
    r["preprocess_s"] = preprocessSeconds;
    r["render_s"] = median(main.seconds);
    r["render_hz"] = main.hz();
    r["other_projection_hz"] = alternate.hz();
    r["other_to_render"] = alternate.hz() / main.hz();
    if (set) {
        r["set_decode_render_s"] = median(setCoded.seconds);
        r["set_to_render"] = median(setCoded.seconds) / median(main.seconds);
        r["set_bytes_per_sample"] = double(set->bytes) / double(setCloud->size());
    }
    if (bare) {
        r["baseline_hz"] = bareLoop.hz();
        r["render_to_baseline"] = median(bareLoop.seconds) / median(main.seconds);
    }
    if (!anchorHz.empty()) {
        r["anchor_variant"] = variant;
        r["anchor_size"] = anchorSide;
        r["anchor_hz"] = median(anchorHz);
        r["render_to_anchor"] = median(main.toAnchor);
        r["other_to_anchor"] = median(alternate.toAnchor);
        if (set) r["set_to_anchor"] = median(setCoded.toAnchor);
        if (bare) r["baseline_to_anchor"] = median(bareLoop.toAnchor);
    }
    r["peak_rss_mib"] = peakResidentMiB();
    if (args.has("json")) {
        std::printf("%s\n", r.dump().c_str());
        return 0;
    }
    const char* otherName = view.perspective ? "orthographic" : "perspective";
    std::printf(
        "volume        %s, %llu samples (%s, %s), %dx%d, %s%s, %d repeats x %d rounds, "
        "%d threads\n",
        volume->info().name.c_str(), (unsigned long long)cloud->size(),
        methodName(options.method).c_str(), kernelName(options.kernel).c_str(), size.width,
        size.height, renderModeName(mode).c_str(), view.perspective ? " perspective" : "", repeat,
        rounds, workerCount());
    std::printf("preprocess    %.4f s (median)\n", preprocessSeconds);
    std::printf("render        %.4f s = %.1f Hz (median)\n", median(main.seconds), main.hz());
    std::printf("%-13s %.4f s = %.1f Hz (median), %.2f x the render's rate\n", otherName,
                median(alternate.seconds), alternate.hz(), alternate.hz() / main.hz());
    if (set)
        std::printf(
            "set-coded     %.4f s = %.1f Hz decode + render (median), %.2f x the render time; "
            "%.2f bytes a sample\n",
            median(setCoded.seconds), setCoded.hz(),
            median(setCoded.seconds) / median(main.seconds),
            double(set->bytes) / double(setCloud->size()));
    if (bare)
        std::printf("bare loop     %.4f s = %.1f Hz; renderer at %.2f x the bare loop\n",
                    median(bareLoop.seconds), bareLoop.hz(),
                    median(bareLoop.seconds) / median(main.seconds));
    if (!anchorHz.empty()) {
        std::printf("anchor        %s, %dx%d, %d threads: %.1f Hz (median)\n", variant.c_str(),
                    anchorSide, anchorSide, workerCount(), median(anchorHz));
        std::printf("              render at %.2f, %s at %.2f", median(main.toAnchor), otherName,
                    median(alternate.toAnchor));
        if (set) std::printf(", set-coded at %.2f", median(setCoded.toAnchor));
        if (bare) std::printf(", bare loop at %.2f", median(bareLoop.toAnchor));
        std::printf(" of it\n");
    } else {
        std::printf("anchor        %s\n", args.has("no-anchors")
                                              ? "not run (--no-anchors)"
                                              : ("none: no " + script.string()).c_str());
    }
    std::printf("peak RSS      %.0f MiB\n", peakResidentMiB());
    return 0;
}

}  // namespace mcvr
