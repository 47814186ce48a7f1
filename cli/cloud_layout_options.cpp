#include "cli/cloud_layout_options.h"

#include <cmath>

#include "core/cloud/chunk_schedule.h"
#include "core/render/camera.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/volume_io/patient_axes.h"

namespace mcvr {
namespace {

constexpr const char* kDefaultSchedule = "4K..";

bool namesVersionTwoOption(const ArgParser& args) {
    for (const char* name : {"precision", "for-size", "chunk-schedule"})
        if (args.has(name)) return true;
    return false;
}

}  // namespace

void addCloudLayoutOptions(ArgParser& args) {
    args.option("format", "v1|v2",
                "file format: v2 stores each chunk as a set of cells of --precision voxels; v1 "
                "stores 16-bit positions in generation order (three to four times the bytes)",
                "v2");
    args.option("precision", "FRACTION",
                "v2 cell edge in voxels, a power of two (default 1/4); not with --format v1");
    args.option("for-size", "WxH",
                "derive --precision from the largest image the cloud is for (a quarter of its "
                "finest pixel) and, without --samples, the sample count (Eq. 17 for it, at most "
                "the default); not with --format v1");
    args.option("max-zoom", "Z", "with --for-size: the deepest zoom those images use", "1");
    args.option("chunk-schedule", "SIZES",
                "v2 chunk sizes: FIRST..CAP doubles from FIRST up to CAP, A,B,...,CAP lists "
                "them, N makes equal chunks (default 4K..the --chunk size); not with --format v1");
}

std::optional<ImageTarget> imageTargetOption(const ArgParser& args) {
    const auto size = args.find("for-size");
    if (!args.has("for-size")) {
        if (args.has("max-zoom")) throw ArgumentError("--max-zoom needs --for-size WxH");
        return std::nullopt;
    }
    const ImageSize image = parseImageSize(*size);
    ImageTarget target{image.width, image.height, parseNumber(args.get("max-zoom"), "--max-zoom")};
    if (!(target.maxZoom >= 1.0) || !std::isfinite(target.maxZoom))
        throw ArgumentError("--max-zoom " + args.get("max-zoom") +
                            ": expected a zoom of at least 1");
    return target;
}

void applyCloudLayoutOptions(const ArgParser& args, const VolumeInfo& volume,
                             PreprocessOptions& options) {
    const std::string format = args.get("format");
    if (format != "v1" && format != "v2")
        throw ArgumentError("--format " + format + ": expected v1 or v2");
    if (format == "v1") {
        if (!volume.density.isIdentity())
            throw ArgumentError(
                "a density mapping is part of the cloud's identity, which format v1 cannot "
                "hold: drop --format v1 (the cloud is written as v3) or the mapping");
        if (!isIndexAligned(volume.axes))
            throw ArgumentError("the volume's patient axes (" + describeAxes(volume.axes) +
                                ") turn its images, which format v1 cannot hold: drop --format "
                                "v1 (the cloud is written as v3)");
        if (namesVersionTwoOption(args))
            throw ArgumentError(
                "--precision, --for-size and --chunk-schedule are options of format v2: drop "
                "them or --format v1");
        return;
    }
    if (args.has("precision") && args.has("for-size"))
        throw ArgumentError(
            "give --precision or --for-size, not both: --for-size derives the "
            "precision");
    if (args.has("chunk") && args.has("chunk-schedule"))
        throw ArgumentError(
            "give --chunk or --chunk-schedule, not both: the schedule's last "
            "size is the chunk size");

    options.coding = ChunkCoding::Set;
    if (const auto target = imageTargetOption(args))
        options.precision = precisionForImages(volume, *target);
    else if (const auto p = args.find("precision"); args.has("precision"))
        options.precision = parseNumber(*p, "--precision");
    const ChunkSizes sizes =
        args.has("chunk-schedule")
            ? ChunkSizes::parse(args.get("chunk-schedule"), "--chunk-schedule")
            : ChunkSizes::parse(options.chunkSamples >= 8192
                                    ? kDefaultSchedule + formatCount(options.chunkSamples)
                                    : formatCount(options.chunkSamples),
                                "--chunk");
    options.chunkSchedule = sizes.schedule;
    options.chunkSamples = sizes.chunkSamples;
}

std::string precisionText(double precision) {
    // Precisions are powers of two: integers from 1 up, unit fractions below.
    if (precision >= 1) return std::to_string(int64_t(std::llround(precision)));
    return "1/" + std::to_string(int64_t(std::llround(1.0 / precision)));
}

std::string describeCloudLayout(const ArgParser& args, const PreprocessOptions& options,
                                int formatVersion) {
    const std::string chunks = ChunkSizes{options.chunkSchedule, options.chunkSamples}.toString();
    const std::string version = 'v' + std::to_string(formatVersion) + ", ";
    if (options.coding != ChunkCoding::Set)
        return version + (options.positions == PositionEncoding::UNorm16 ? "16-bit" : "float32") +
               " positions, chunks of " + chunks;
    std::string text = version + "set-coded at " + precisionText(options.precision) + " voxel";
    if (const auto target = imageTargetOption(args))
        text += " (for " + std::to_string(target->width) + "x" + std::to_string(target->height) +
                " at zoom " + args.get("max-zoom") + ")";
    return text + ", chunks " + chunks;
}

}  // namespace mcvr
