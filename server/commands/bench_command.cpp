// mcvr-server bench VOLUME: end-to-end figures measured in one run. The
// volume is read once; then in-memory preprocessing and rendering of the
// whole cloud (X-ray, shaded or depth-cued, orthographic and perspective)
// are each repeated and their medians reported, beside the bare projection
// loop on the same points and the shared anchors' bare scatter loops when
// they are there, and in X-ray mode the coarse projection of a residual
// cloud, so that the ratios between them are visible (a shared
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
#include "core/render/coarse_projection.h"
#include "core/render/pixel_map.h"
#include "core/render/scatter_anchors.h"
#include "core/render/weighted_accumulator.h"
#include "core/sampling/coarse_grid.h"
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

// The same samples set-coded at a quarter voxel in 64K chunks, decoded
// straight into the image as a streaming client can: beside the render of
// the 16-bit positions.
struct SetCodedRender {
    PointCloud cloud;
    SetCodedChunks set;
    ChunkDecoder decoder;
    Accumulator image;

    SetCodedRender(SlabSource& volume, PreprocessOptions options, ImageSize size)
        : cloud(preprocess(volume, withSetCoding(options))),
          set(cloud),
          decoder(cloud.header()),
          image(size) {}

    void operator()(const Camera& camera) {
        image.reset();
        image.addChunks(decoder, set.refs, camera);
    }

    double bytesPerSample() const { return double(set.bytes) / double(cloud.size()); }

    static PreprocessOptions withSetCoding(PreprocessOptions options) {
        options.coding = ChunkCoding::Set;
        return options;
    }
};

ArgParser benchArguments() {
    ArgParser args(
        "mcvr-server bench VOLUME [options]",
        "Reads the volume once, then reports medians over the repeats of in-memory\n"
        "preprocessing time and of rendering the whole cloud in the mode, orthographic and\n"
        "perspective (at the same scale in the plane of the origin); in X-ray mode also of\n"
        "decoding the same samples set-coded (1/4 voxel, 64K chunks) straight into the image\n"
        "and of the bare loop that projects the same 6-byte points into a 32-bit image, and of\n"
        "the coarse projection of a residual cloud at K = 4 (both projections). Where\n"
        "the shared anchors are (../shared/anchors from the working directory, or --anchors),\n"
        "each round runs them first and the figures are given as fractions of their bare\n"
        "scatter loop on as many threads.");
    args.positional("VOLUME", "a volume (see preprocess --help)");
    args.option("samples", "N", "samples per cloud", "16M");
    addViewOptions(args, "512x512", "30", "20");
    args.options({
        {"mode", "xray|shaded|depth", "what to render (shaded: default lights, depth: linear cue)",
         "xray"},
        {"repeat", "N", "repetitions of each measurement", "15"},
        {"rounds", "N", "rounds of anchors then renders; medians over them", "1"},
        {"anchors", "DIR", "folder of the anchors' run.sh", "../shared/anchors"},
        {"anchor-repeat", "N", "repetitions the anchors take", "5"},
    });
    args.flag("no-anchors", "do not run the anchors");
    args.flag("json", "print one JSON object instead of a table");
    addSamplingOptions(args);
    addVolumeOptions(args);
    return args;
}

// The other projection at the same scale in the plane of the origin, so
// that both cover the same pixels.
ViewParams otherProjection(const ViewParams& view) {
    ViewParams other = view;
    other.perspective = !view.perspective;
    if (other.perspective) other.fovDeg = 2.0 * std::atan(1.0 / view.distance) * 180.0 / M_PI;
    return other;
}

// The options of one run, read and checked.
struct BenchSettings {
    int repeat = 0, rounds = 0, anchorRepeat = 0;
    RenderMode mode = RenderMode::XRay;
    ImageSize size;
    ViewParams view;
    PreprocessOptions options;
    // The anchors' script, and whether it runs.
    std::filesystem::path script;
    bool anchors = false;
    std::string variant;
    int anchorSide = 0;
};

BenchSettings benchSettings(const ArgParser& args) {
    BenchSettings s;
    s.repeat = int(parseInteger(args.get("repeat"), "--repeat", 1, 1000));
    s.rounds = int(parseInteger(args.get("rounds"), "--rounds", 1, 100));
    s.anchorRepeat = int(parseInteger(args.get("anchor-repeat"), "--anchor-repeat", 1, 100));
    s.mode = parseRenderMode(args.get("mode"));
    s.size = sizeOption(args);
    s.view = viewOptions(args);
    s.options = samplingOptions(args, parseCount(args.get("samples"), "--samples"));
    s.script = std::filesystem::path(args.get("anchors")) / "run.sh";
    s.anchors = !args.has("no-anchors") && std::filesystem::exists(s.script);
    s.variant = anchorVariant(s.mode);
    // The anchors time 256^2 and 512^2 only; other sizes are held to 512^2.
    s.anchorSide = s.size.width == s.size.height && s.size.width <= 512 ? s.size.width : 512;
    return s;
}

// What each round times, in order; an empty one is not timed.
struct BenchRenders {
    std::function<void()> main, other, setCoded, bareLoop;
};

// The figures of every round, and the anchor's rate in each.
struct BenchFigures {
    Figure main, other, setCoded, bareLoop;
    std::vector<double> anchorHz;
};

// The anchor's rate for the variant at the side on as many threads as the
// renders use, or 0 when the anchors printed none.
double anchorRate(const std::filesystem::path& script, int repeat, const std::string& variant,
                  int side) {
    if (auto f = findAnchor(runAnchors(script, repeat), variant, side, workerCount()))
        return f->medianHz;
    return 0.0;
}

// Rounds of the anchors (when they run) then every render.
BenchFigures timeRounds(const BenchRenders& renders, const BenchSettings& s) {
    BenchFigures figures;
    for (int round = 0; round < s.rounds; ++round) {
        const double anchor =
            s.anchors ? anchorRate(s.script, s.anchorRepeat, s.variant, s.anchorSide) : 0.0;
        if (anchor > 0.0) figures.anchorHz.push_back(anchor);
        auto time = [&](Figure& figure, const std::function<void()>& f) {
            if (!f) return;
            figure.seconds.push_back(medianSeconds(s.repeat, f));
            if (anchor > 0.0) figure.toAnchor.push_back(1.0 / figure.seconds.back() / anchor);
        };
        time(figures.main, renders.main);
        time(figures.other, renders.other);
        time(figures.setCoded, renders.setCoded);
        time(figures.bareLoop, renders.bareLoop);
    }
    return figures;
}

// The figures beside the anchor's, as fractions of it.
void addAnchorFigures(nlohmann::json& r, const BenchFigures& f, const std::string& variant,
                      int side) {
    if (f.anchorHz.empty()) return;
    r["anchor_variant"] = variant;
    r["anchor_size"] = side;
    r["anchor_hz"] = median(f.anchorHz);
    r["render_to_anchor"] = median(f.main.toAnchor);
    r["other_to_anchor"] = median(f.other.toAnchor);
    if (!f.setCoded.seconds.empty()) r["set_to_anchor"] = median(f.setCoded.toAnchor);
    if (!f.bareLoop.seconds.empty()) r["baseline_to_anchor"] = median(f.bareLoop.toAnchor);
}

// The render figures; `r` already holds the run's settings.
void addRenderFigures(nlohmann::json& r, const BenchFigures& f,
                      std::optional<double> setBytesPerSample) {
    r["render_s"] = median(f.main.seconds);
    r["render_hz"] = f.main.hz();
    r["other_projection_hz"] = f.other.hz();
    r["other_to_render"] = f.other.hz() / f.main.hz();
    if (setBytesPerSample) {
        r["set_decode_render_s"] = median(f.setCoded.seconds);
        r["set_to_render"] = median(f.setCoded.seconds) / median(f.main.seconds);
        r["set_bytes_per_sample"] = *setBytesPerSample;
    }
    if (!f.bareLoop.seconds.empty()) {
        r["baseline_hz"] = f.bareLoop.hz();
        r["render_to_baseline"] = median(f.bareLoop.seconds) / median(f.main.seconds);
    }
}

// The anchor's line of the table, or why there is none.
void printAnchorFigures(const nlohmann::json& r, const char* otherName,
                        const std::string& noAnchor) {
    if (!r.contains("anchor_hz")) {
        std::printf("anchor        %s\n", noAnchor.c_str());
        return;
    }
    const int side = r["anchor_size"].get<int>();
    std::printf("anchor        %s, %dx%d, %d threads: %.1f Hz (median)\n",
                r["anchor_variant"].get<std::string>().c_str(), side, side, r["threads"].get<int>(),
                r["anchor_hz"].get<double>());
    std::printf("              render at %.2f, %s at %.2f", r["render_to_anchor"].get<double>(),
                otherName, r["other_to_anchor"].get<double>());
    if (r.contains("set_to_anchor"))
        std::printf(", set-coded at %.2f", r["set_to_anchor"].get<double>());
    if (r.contains("baseline_to_anchor"))
        std::printf(", bare loop at %.2f", r["baseline_to_anchor"].get<double>());
    std::printf(" of it\n");
}

// The table a user reads: the JSON figures, with the rounds' median
// seconds beside their rates.
void printFigures(const nlohmann::json& r, const BenchFigures& f, const std::string& noAnchor) {
    const bool perspective = r["perspective"].get<bool>();
    std::printf(
        "volume        %s, %llu samples (%s, %s), %dx%d, %s%s, %d repeats x %d rounds, "
        "%d threads\n",
        r["volume"].get<std::string>().c_str(), (unsigned long long)r["samples"].get<uint64_t>(),
        r["method"].get<std::string>().c_str(), r["kernel"].get<std::string>().c_str(),
        r["width"].get<int>(), r["height"].get<int>(), r["mode"].get<std::string>().c_str(),
        perspective ? " perspective" : "", r["repeat"].get<int>(), r["rounds"].get<int>(),
        r["threads"].get<int>());
    std::printf("preprocess    %.4f s (median)\n", r["preprocess_s"].get<double>());
    std::printf("render        %.4f s = %.1f Hz (median)\n", median(f.main.seconds), f.main.hz());
    const char* otherName = perspective ? "orthographic" : "perspective";
    std::printf("%-13s %.4f s = %.1f Hz (median), %.2f x the render's rate\n", otherName,
                median(f.other.seconds), f.other.hz(), f.other.hz() / f.main.hz());
    if (r.contains("set_bytes_per_sample"))
        std::printf(
            "set-coded     %.4f s = %.1f Hz decode + render (median), %.2f x the render time; "
            "%.2f bytes a sample\n",
            median(f.setCoded.seconds), f.setCoded.hz(), r["set_to_render"].get<double>(),
            r["set_bytes_per_sample"].get<double>());
    if (r.contains("baseline_hz"))
        std::printf("bare loop     %.4f s = %.1f Hz; renderer at %.2f x the bare loop\n",
                    median(f.bareLoop.seconds), f.bareLoop.hz(),
                    r["render_to_baseline"].get<double>());
    printAnchorFigures(r, otherName, noAnchor);
    if (r.contains("coarse_s"))
        std::printf("coarse K=%d   %.4f s, %s %.4f s (median; lattice step %d, %d)\n",
                    r["coarse_factor"].get<int>(), r["coarse_s"].get<double>(), otherName,
                    r["coarse_other_s"].get<double>(), r["coarse_step"].get<int>(),
                    r["coarse_other_step"].get<int>());
    std::printf("peak RSS      %.0f MiB\n", r["peak_rss_mib"].get<double>());
}

// Everything a round renders from: the cloud in the mode under both
// projections, and in X-ray mode the same samples set-coded and the bare
// loop's state. Its renders refer to it, so it stays where it was made.
struct BenchScene {
    std::optional<PointCloud> cloud;
    double preprocessSeconds = 0.0;
    std::optional<ShadingTable> table;
    Camera camera, other;
    std::optional<SetCodedRender> setCoded;
    PixelMap map;
    std::vector<uint32_t> bareImage;
    BareProjectionLoop bareLoop;

    BenchScene(InMemoryVolume& volume, const BenchSettings& s)
        : camera(volume.info(), s.view, s.size),
          other(volume.info(), otherProjection(s.view), s.size),
          map(preprocessed(volume, s)) {
        if (s.mode == RenderMode::Shaded) {
            addNormals(*cloud, volume);
            table.emplace(sceneInIndexFrame(defaultScene(s.mode), volume.info().axes));
        }
        if (s.mode == RenderMode::XRay) setCoded.emplace(volume, s.options, s.size);
    }
    BenchScene(const BenchScene&) = delete;
    BenchScene& operator=(const BenchScene&) = delete;

    // Preprocesses the cloud (timed) and returns the bare loop's map of it.
    PixelMap preprocessed(InMemoryVolume& volume, const BenchSettings& s) {
        preprocessSeconds = medianSeconds(s.repeat, [&] {
            cloud.reset();
            cloud.emplace(preprocess(volume, s.options));
        });
        return PixelMap::forPositions(cloud->header(), PositionEncoding::UNorm16, camera);
    }

    BenchRenders renders(RenderMode mode) {
        BenchRenders r;
        r.main = renderOnce(*cloud, camera, mode, table ? &*table : nullptr);
        r.other = renderOnce(*cloud, other, mode, table ? &*table : nullptr);
        if (setCoded) r.setCoded = [this] { (*setCoded)(camera); };
        if (mode == RenderMode::XRay && cloud->header().positions == PositionEncoding::UNorm16)
            r.bareLoop = [this] {
                bareLoop.run(cloud->positions().unorm16, cloud->size(), map, camera.size(),
                             bareImage);
            };
        return r;
    }
};

nlohmann::json benchJson(const VolumeInfo& volume, const BenchSettings& s, const BenchScene& scene,
                         const BenchFigures& figures) {
    nlohmann::json r;
    r["volume"] = volume.name;
    r["method"] = methodName(s.options.method);
    r["kernel"] = kernelName(s.options.kernel);
    r["mode"] = renderModeName(s.mode);
    r["samples"] = scene.cloud->size();
    r["width"] = s.size.width;
    r["height"] = s.size.height;
    r["perspective"] = s.view.perspective;
    r["repeat"] = s.repeat;
    r["rounds"] = s.rounds;
    r["threads"] = workerCount();
    r["preprocess_s"] = scene.preprocessSeconds;
    addRenderFigures(
        r, figures,
        scene.setCoded ? std::optional(scene.setCoded->bytesPerSample()) : std::nullopt);
    addAnchorFigures(r, figures, s.variant, s.anchorSide);
    r["peak_rss_mib"] = peakResidentMiB();
    return r;
}

// The coarse projection of a residual cloud of the volume at K = 4
// (coarse_projection.h), both projections: what a residual render pays
// before its samples. Its grid is fitted here; the projection reads only
// the factor and F of the header.
void addCoarseFigures(nlohmann::json& r, InMemoryVolume& volume, const BenchScene& scene,
                      int repeat) {
    constexpr int kFactor = 4;
    CloudHeader header;
    header.volume = volume.info();
    ResidualFields fields;
    fields.factor = kFactor;
    for (const float v : volume.samples()) fields.densityMass += v;
    header.residual = fields;
    const CoarseGrid grid = fitCoarseGrid(volume, kFactor, CoarseFit::TentMean);
    const auto seconds = [&](const Camera& camera) {
        return medianSeconds(repeat, [&] { coarseProjection(grid, header, camera); });
    };
    r["coarse_factor"] = kFactor;
    r["coarse_s"] = seconds(scene.camera);
    r["coarse_other_s"] = seconds(scene.other);
    r["coarse_step"] = coarseLatticeStep(scene.camera, volume.info(), kFactor);
    r["coarse_other_step"] = coarseLatticeStep(scene.other, volume.info(), kFactor);
}

}  // namespace

int runBench(int argc, char** argv) {
    ArgParser args = benchArguments();
    if (!args.parse(argc, argv)) return 0;
    BenchSettings settings = benchSettings(args);
    auto file = openVolume(args.positionalValue(0), volumeOptions(args));
    auto volume = readAll(*file);
    file.reset();
    settings.options.slabBytes = size_t(volume->info().voxelCount()) * 16 + (size_t(1) << 20);
    BenchScene scene(*volume, settings);
    const BenchFigures figures = timeRounds(scene.renders(settings.mode), settings);
    nlohmann::json r = benchJson(volume->info(), settings, scene, figures);
    if (settings.mode == RenderMode::XRay) addCoarseFigures(r, *volume, scene, settings.repeat);
    if (args.has("json"))
        std::printf("%s\n", r.dump().c_str());
    else
        printFigures(r, figures,
                     args.has("no-anchors") ? "not run (--no-anchors)"
                                            : "none: no " + settings.script.string());
    return 0;
}

}  // namespace mcvr
