// mcvr-server render (CLOUD.mcpc | VOLUME) -o IMAGE.png: the X-ray, shaded or
// depth-cued image of a cloud prefix (or of a volume sampled in memory), with the
// samples used and the image's own estimated error.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli/cloud_layout_options.h"
#include "cli/command_options.h"
#include "cli/shading_options.h"
#include "core/cloud/cloud_reader.h"
#include "core/image/image_quantization.h"
#include "core/image/progressive_frames.h"
#include "core/render/film.h"
#include "core/render/view_budget.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/util/progress_bar.h"
#include "server/commands/commands.h"
#include "server/commands/residual_render.h"
#include "server/commands/weighted_render.h"

namespace mcvr {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// The samples the image asks for: --prefix, --samples N, --samples auto
// (Eq. 17 for this size and brightness), or `fallback`.
uint64_t requestedSamples(const ArgParser& args, uint64_t needed, uint64_t fallback) {
    if (auto prefix = args.find("prefix")) return parseCount(*prefix, "--prefix");
    if (auto samples = args.find("samples"))
        return *samples == "auto" ? needed : parseCount(*samples, "--samples");
    return fallback;
}

PointCloud loadInput(const ArgParser& args, uint64_t needed) {
    const std::string input = args.positionalValue(0);
    if (isCloudPath(input)) {
        std::string warning;
        PointCloud cloud = readCloud(std::filesystem::path(input),
                                     requestedSamples(args, needed, kAllSamples), &warning);
        if (!warning.empty()) std::fprintf(stderr, "warning: %s\n", warning.c_str());
        return cloud;
    }
    auto volume = openVolume(input, volumeOptions(args));
    PreprocessOptions options =
        samplingOptions(args, requestedSamples(args, needed, uint64_t(1) << 24));
    ProgressBar bar("sample");
    options.progress = [&](const std::string& phase, double f) {
        bar.update(phase == "scan" ? 0.2 * f : 0.2 + 0.8 * f, phase);
    };
    return preprocessForRender(args, *volume, options);
}

// Frames at each doubling of the sample count, accumulated progressively as
// a streaming client would: each frame adds only the samples it lacks.
void renderProgressive(const PointCloud& cloud, const Camera& camera, Film& film,
                       const std::filesystem::path& dir) {
    ProgressiveFrames frames(dir);
    const uint64_t total = cloud.size();
    while (film.samples() < total) {
        const uint64_t done = film.samples(), next = std::min(total, frames.next());
        film.addSamples(cloud, done, next, camera);
        const double rms = frames.write(film);
        std::printf("frame %2d     %10llu samples  %7.3f gray levels RMS (estimated)\n",
                    frames.frames() - 1, (unsigned long long)next, rms);
    }
}

// How finely the cloud holds its positions: 16-bit fixed point or float32
// over the frame, or, set-coded, cells of `precision` voxels, which over
// the frame's longest side are worth ceil(log2(side / precision)) bits.
std::string storedPrecision(const CloudHeader& header) {
    if (header.chunkCoding != ChunkCoding::Set)
        return header.positions == PositionEncoding::UNorm16 ? "16" : "float32";
    const glm::dvec3 side = header.frame.hi - header.frame.lo;
    const double cells = std::max({side.x, side.y, side.z}) / header.precision;
    return "cells of " + precisionText(header.precision) + " voxel, " +
           std::to_string(int(std::ceil(std::log2(cells)))) + " bits";
}

// The samples used against what this image needs (Eq. 17 for the samples
// that land in it), the positions' useful precision, and the warnings.
void printBudget(const Film& film, const CloudHeader& header, const Camera& camera) {
    const Accumulator& acc = *film.counts();
    const double brightness = film.settings().brightness;
    const ViewBudget b = viewBudget(acc, header.volume, camera, brightness);
    const double zoom = camera.view().zoom;
    std::printf("samples      %llu (Eq. 17 asks %llu for one gray level at B = %g)\n",
                (unsigned long long)b.samples,
                (unsigned long long)samplesForOneGrayLevel(acc.size(), brightness), brightness);
    std::printf("in image     %llu samples (%.2f %%), %.1f a pixel on average\n",
                (unsigned long long)b.samplesInImage, 100.0 * b.fractionInImage,
                double(b.samplesInImage) / double(acc.size().pixels()));
    // The estimate falls as 1 / sqrt(M) for the same image: what this image
    // would reach at the count it needs (one level at most, and close to one
    // whenever every pixel holds a small share of the samples).
    const double rms = film.estimatedRmsGray();
    std::printf(
        "this view    needs %llu samples for one gray level at B = %g (this image would "
        "then err about %.3f)\n",
        (unsigned long long)b.samplesNeeded, brightness,
        rms * std::sqrt(double(b.samples) / double(b.samplesNeeded)));
    if (zoom != 1.0)
        std::printf(
            "             at zoom %g, B = %g keeps the gray levels of zoom 1 and needs %llu\n",
            zoom, brightness * zoom * zoom,
            (unsigned long long)std::ceil(double(b.samplesNeeded) * std::pow(zoom, 4)));
    std::printf("rms error    %.3f gray levels (estimated)\n", rms);
    std::printf("positions    %d bits per axis resolve a quarter pixel (the cloud stores %s)\n",
                b.positionBits, storedPrecision(header).c_str());
    if (b.samples < b.samplesNeeded)
        std::fprintf(stderr,
                     "warning: %llu samples are fewer than the %llu this image needs for an error "
                     "under one gray level; the noise is reported above, not hidden\n",
                     (unsigned long long)b.samples, (unsigned long long)b.samplesNeeded);
    if (acc.overflowed())
        std::fprintf(stderr,
                     "warning: a pixel received more than %llu samples and stays at that count; "
                     "render a shorter --prefix or a larger image\n",
                     (unsigned long long)Accumulator::kMaxCount);
}

// The command line: what render reads, draws and writes.
ArgParser renderArguments() {
    ArgParser args(
        "mcvr-server render (CLOUD.mcpc | VOLUME) -o IMAGE.png [options]",
        "Projects the samples of a cloud (or of a volume sampled in memory) and counts them per\n"
        "pixel: a simulated X-ray image I = M_uv / M, written as 8-bit Eq. 15 and optionally as\n"
        "float. Prints the samples used and the image's estimated RMS error in gray levels.");
    args.positional("INPUT", "a point cloud (.mcpc) or a volume (see preprocess --help)");
    args.option("output", "IMAGE.png", "the 8-bit image (PNG, or any format OpenImageIO writes)");
    args.alias('o', "output");
    args.option("float", "IMAGE.exr", "also write I unquantized as one-channel float EXR");
    addViewOptions(args);
    addBrightnessOption(args);
    args.options({
        {"prefix", "N", "render the first N samples of the cloud"},
        {"samples", "N|auto",
         "samples to render; auto = Eq. 17's count for one gray level at this size"},
        {"progressive", "DIR", "also write frames at each doubling of the samples to DIR"},
    });
    addSamplingOptions(args);
    addVolumeOptions(args);
    addShadingOptions(args);
    return args;
}

}  // namespace

int runRender(int argc, char** argv) {
    ArgParser args = renderArguments();
    if (!args.parse(argc, argv)) return 0;

    const std::string input = args.positionalValue(0);
    if (isCloudPath(input) && CloudReader(std::filesystem::path(input)).header().residual)
        return renderResidual(args);
    const ImageSize size = sizeOption(args);
    // Eq. 17 at the brightness asked for, else 1/16 in every mode.
    const uint64_t needed = samplesForOneGrayLevel(size, brightnessOption(args));
    const auto loadStart = Clock::now();
    const PointCloud cloud = loadInput(args, needed);
    // No sample leaves every estimate 0/0: there is no image to report on.
    if (cloud.size() == 0)
        throw ArgumentError(args.positionalValue(0) +
                            ": no samples to render (the cloud holds none, or --prefix or "
                            "--samples asks for none); render a cloud of at least one sample");
    const double loadSeconds = secondsSince(loadStart);
    const ShadingRequest request = shadingOptions(args);
    const bool weighted = request.mode != RenderMode::XRay;
    if (weighted) checkWeightedRender(args, request, cloud);

    Film film(cloud.header(),
              {size, request.mode, request.scene, displayBrightness(args, request)});
    const Camera camera(cloud.header().volume, viewOptions(args), size);
    const auto renderStart = Clock::now();
    if (auto dir = args.find("progressive"))
        renderProgressive(cloud, camera, film, *dir);
    else
        film.addSamples(cloud, 0, cloud.size(), camera);
    const double renderSeconds = secondsSince(renderStart);
    const std::string png = args.get("output");
    film.writeFiles(png, args.find("float"));

    if (weighted) {
        printWeightedRender(png, request, film);
    } else {
        std::printf("image        %s (%s)\n", png.c_str(), toString(size).c_str());
        printBudget(film, cloud.header(), camera);
    }
    std::printf("load         %.3f s\n", loadSeconds);
    std::printf("render       %.3f s\n", renderSeconds);
    return 0;
}

}  // namespace mcvr
