// mcvr-server preprocess VOLUME -o CLOUD.mcpc: a volume becomes an ordered
// point cloud file, written through a temporary file and renamed at the end.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>

#include "cli/cloud_layout_options.h"
#include "cli/command_options.h"
#include "cli/shading_options.h"
#include "core/cloud/cloud_writer.h"
#include "core/render/view_budget.h"
#include "core/sampling/residual_choice.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/util/progress_bar.h"
#include "core/util/resource_usage.h"
#include "protocol/cloud_params.h"
#include "server/commands/commands.h"

namespace mcvr {
namespace {

struct SampleChoice {
    uint64_t count = 0;
    std::string reason;  ///< why, when the count was not given
};

// --samples when given; with --for-size and no --samples, the default capped
// at Eq. 17 for the largest image the cloud is for (at zoom Z shown at
// B Z^2, the gray levels of zoom 1): more would only push the error of
// those images further under one gray level, at the cost of bytes.
SampleChoice chooseSamples(const ArgParser& args) {
    const uint64_t given = parseCount(args.get("samples"), "--samples");
    const auto target = imageTargetOption(args);
    if (args.has("samples") || !target) return {given, ""};
    const ImageSize size{target->width, target->height};
    const uint64_t needed = samplesForZoomedImage(size, target->maxZoom);
    const std::string why = "Eq. 17 for " + toString(size) + " at zoom " + args.get("max-zoom") +
                            " (B = 1/16, gray levels of zoom 1) is " + formatCount(needed);
    if (needed < given)
        return {needed, "chose " + formatCount(needed) + " samples: " + why +
                            ", enough for one gray level and fewer than the default " +
                            args.get("samples")};
    return {given, "kept the default " + args.get("samples") + " samples: " + why +
                       "; pass --samples " + formatCount(needed) + " for one gray level"};
}

// --residual K|auto: a residual cloud (X-ray only, so none of the shading
// extras), in the words of the cloud query.
std::optional<int> residualFactor(const ArgParser& args) {
    const auto text = args.find("residual");
    if (!text) return std::nullopt;
    const ShadedSampling shading = shadedSamplingOptions(args);
    if (shading.normals || shading.surfaceEnhance)
        throw ArgumentError(
            "--residual makes an X-ray cloud: it takes neither --normals nor "
            "--surface-enhance; drop them, or drop --residual for a shaded cloud");
    return protocol::parseResidual(*text, "--residual");
}

// The cloud, for a residual one its coarse grid, and for --residual auto
// what each candidate would cost.
struct Drawn {
    PointCloud cloud;
    std::optional<CoarseGrid> coarse;
    std::vector<ResidualCandidate> candidates;
};

Drawn draw(const ArgParser& args, SlabSource& volume, const PreprocessOptions& options) {
    const auto factor = residualFactor(args);
    if (factor && *factor != protocol::CloudParams::kAutoResidual) {
        ResidualCloud rc = preprocessResidual(volume, options, *factor);
        return {std::move(rc.cloud), std::move(rc.coarse), {}};
    }
    std::vector<ResidualCandidate> candidates;
    if (factor) {
        ResidualChoice choice = chooseResidualFor(volume, options, imageTargetOption(args));
        candidates = choice.candidates;
        if (choice.plan) {
            ResidualCloud rc = drawResidual(volume, options, std::move(*choice.plan));
            return {std::move(rc.cloud), std::move(rc.coarse), std::move(candidates)};
        }
    }
    return {preprocessForShading(volume, options, shadedSamplingOptions(args)), std::nullopt,
            std::move(candidates)};
}

// The table --residual auto chose from.
void printCandidates(const Drawn& drawn) {
    const int chosen = drawn.cloud.header().residual ? drawn.cloud.header().residual->factor : 0;
    for (const ResidualCandidate& c : drawn.candidates)
        std::printf("%s %s%s\n", &c == &drawn.candidates.front() ? "auto        " : "            ",
                    describeCandidate(c).c_str(), c.factor == chosen ? "  <- chosen" : "");
}

// The command line: what preprocess reads, draws and writes.
ArgParser preprocessArguments() {
    ArgParser args("mcvr-server preprocess VOLUME -o CLOUD.mcpc [options]",
                   "Draws samples with density proportional to the volume's reconstructed density\n"
                   "and stores them in generation order: every prefix of the file is itself an\n"
                   "unbiased cloud. The volume is read slab by slab, never whole.");
    args.positional("VOLUME",
                    "NRRD (.nrrd, .nhdr), MetaImage (.mhd, .mha), NIfTI (.nii, .nii.gz),\n"
                    "a DICOM series (the folder of its slice files) or raw (.raw[.gz]\n"
                    "with --dims, --type). Where the file gives an orientation (DICOM\n"
                    "Image Orientation/Position, NIfTI sform or qform, NRRD space\n"
                    "directions in a patient space), azimuth and elevation turn the\n"
                    "view in the patient's LPS axes ('info' prints them)");
    args.option("output", "CLOUD.mcpc", "the point-cloud file to write");
    args.alias('o', "output");
    args.options({
        {"samples", "N", "samples to draw (K, M, G are powers of two)", "16M"},
        {"slab-mb", "MB", "memory for volume data held at once", "160"},
        {"residual", "K|auto",
         "draw a residual cloud (format version 3, X-ray, tent kernel): a coarse grid of every\n"
         "K-th voxel (K = 2, 4 or 8) stored with the cloud, and samples of the signed\n"
         "residual density - g, which need (D/F)^2 of the samples for the same error;\n"
         "auto measures D for each K and draws whichever of them or the plain cloud needs\n"
         "the fewest bytes for one gray level at --for-size (else 512x512)"},
    });
    addSamplingOptions(args);
    addVolumeOptions(args);
    addCloudLayoutOptions(args);
    addShadedSamplingOptions(args);
    return args;
}

// The bar's share of each phase; --residual auto's passes take the first third.
std::function<void(const std::string&, double)> progressOn(ProgressBar& bar,
                                                           const ArgParser& args) {
    const double choosing = args.find("residual") == std::optional<std::string>("auto") ? 0.3 : 0.0;
    return [&bar, choosing](const std::string& phase, double f) {
        if (phase == "choose") return bar.update(choosing * f, phase);
        const double rest = 1.0 - choosing;
        bar.update(choosing + rest * (phase == "scan" ? 0.2 * f : 0.2 + 0.7 * f), phase);
    };
}

void printSummary(const ArgParser& args, const PreprocessOptions& options, const Drawn& drawn,
                  const SampleChoice& samples, double sampleSeconds) {
    const std::string input = args.positionalValue(0), output = args.get("output");
    const auto bytes = std::filesystem::file_size(output);
    const PointCloud& cloud = drawn.cloud;
    const auto& h = cloud.header();
    std::printf("cloud        %s\n", output.c_str());
    std::printf("volume       %s (%lldx%lldx%lld)\n", input.c_str(), (long long)h.volume.dims[0],
                (long long)h.volume.dims[1], (long long)h.volume.dims[2]);
    std::printf("samples      %llu (%s, %s kernel, seed %llu)\n", (unsigned long long)h.sampleCount,
                methodName(h.method).c_str(), kernelName(h.kernel).c_str(),
                (unsigned long long)h.seed);
    if (!samples.reason.empty()) std::printf("             %s\n", samples.reason.c_str());
    std::printf("sampling     %.3f s\n", sampleSeconds);
    const std::string layout = describeCloudLayout(args, options, h.formatVersion);
    std::printf("format       %s\n",
                (h.residual ? layout + ", after a coarse grid section" : layout).c_str());
    std::printf("file         %.1f MB, %.2f bytes per sample\n", double(bytes) / 1e6,
                double(bytes) / double(h.sampleCount));
    printCandidates(drawn);
    if (h.residual)
        std::printf("residual     K = %d (%s means), D/F = %.3f\n", h.residual->factor,
                    h.residual->fit.c_str(), h.residual->residualMass() / h.residual->densityMass);
    std::printf("id           %s\n", h.contentHash().c_str());
    std::printf("peak memory  %.0f MiB resident (the cloud itself: %.0f MiB)\n", peakResidentMiB(),
                double(h.sampleCount) * cloud.bytesPerSample() / 1048576.0);
}

}  // namespace

int runPreprocess(int argc, char** argv) {
    ArgParser args = preprocessArguments();
    if (!args.parse(argc, argv)) return 0;

    const SampleChoice samples = chooseSamples(args);
    PreprocessOptions options = samplingOptions(args, samples.count);
    options.slabBytes = size_t(parseInteger(args.get("slab-mb"), "--slab-mb", 1, 1 << 20)) << 20;
    auto volume = openVolume(args.positionalValue(0), volumeOptions(args));
    applyCloudLayoutOptions(args, volume->info(), options);

    ProgressBar bar("preprocess");
    options.progress = progressOn(bar, args);
    const auto start = std::chrono::steady_clock::now();
    const Drawn drawn = draw(args, *volume, options);
    const double sampleSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    saveCloud(
        args.get("output"), drawn.cloud,
        [&](uint64_t done, uint64_t total) {
            bar.update(0.9 + 0.1 * double(done) / double(std::max<uint64_t>(total, 1)), "write");
        },
        drawn.coarse ? &*drawn.coarse : nullptr);
    bar.finish();
    printSummary(args, options, drawn, samples, sampleSeconds);
    return 0;
}

}  // namespace mcvr
