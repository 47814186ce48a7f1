// mcvr-server bench VOLUME: end-to-end figures measured in one run. The
// volume is read once; then in-memory preprocessing and orthographic X-ray
// rendering of the whole cloud are each repeated and their medians
// reported, beside the bare projection loop on the same points so that the
// ratio between them is visible (a shared machine is noisy; ratios measured
// in one run are not).

#include <algorithm>
#include <chrono>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli/command_options.h"
#include "core/cloud/chunk_codec.h"
#include "core/render/accumulator.h"
#include "core/render/bare_loop.h"
#include "core/render/pixel_map.h"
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

}  // namespace

int runBench(int argc, char** argv) {
    ArgParser args(
        "mcvr-server bench VOLUME [options]",
        "Reads the volume once, then reports medians over the repeats of in-memory\n"
        "preprocessing time and of orthographic X-ray rendering of the whole cloud,\n"
        "beside the bare loop that projects the same 6-byte points into a 32-bit image,\n"
        "and of decoding the same samples set-coded (1/4 voxel, 64K chunks) straight\n"
        "into the image.");
    args.positional("VOLUME", "a volume (see preprocess --help)");
    args.option("samples", "N", "samples per cloud", "16M");
    addViewOptions(args, "512x512", "30", "20");
    args.option("repeat", "N", "repetitions of each measurement", "15");
    args.flag("json", "print one JSON object instead of a table");
    addSamplingOptions(args);
    addVolumeOptions(args);
    if (!args.parse(argc, argv)) return 0;

    const int repeat = int(parseInteger(args.get("repeat"), "--repeat", 1, 1000));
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
    const Camera camera(volume->info(), viewOptions(args), size);
    Accumulator acc(size);
    const double renderSeconds = medianSeconds(repeat, [&] {
        acc.reset();
        acc.add(cloud->header(), cloud->positions(), camera);
    });
    // The same samples set-coded at a quarter voxel in 64K chunks, decoded
    // straight into the image as a streaming client can: beside the render
    // of the 16-bit positions above.
    PreprocessOptions setOptions = options;
    setOptions.coding = ChunkCoding::Set;
    const PointCloud setCloud = preprocess(*volume, setOptions);
    const SetCodedChunks set(setCloud);
    const ChunkDecoder decoder(setCloud.header());
    const double setSeconds = medianSeconds(repeat, [&] {
        acc.reset();
        acc.addChunks(decoder, set.refs, camera);
    });
    double baselineSeconds = 0.0;
    if (cloud->header().positions == PositionEncoding::UNorm16) {
        const PixelMap map =
            PixelMap::forPositions(cloud->header(), PositionEncoding::UNorm16, camera);
        std::vector<uint32_t> image;
        baselineSeconds = medianSeconds(repeat, [&] {
            bareProjectionLoop(cloud->positions().unorm16, cloud->size(), map, size, image);
        });
    }

    nlohmann::json r;
    r["volume"] = volume->info().name;
    r["method"] = methodName(options.method);
    r["kernel"] = kernelName(options.kernel);
    r["samples"] = cloud->size();
    r["width"] = size.width;
    r["height"] = size.height;
    r["repeat"] = repeat;
    r["threads"] = workerCount();
    r["preprocess_s"] = preprocessSeconds;
    r["render_s"] = renderSeconds;
    r["render_hz"] = 1.0 / renderSeconds;
    r["set_decode_render_s"] = setSeconds;
    r["set_to_render"] = setSeconds / renderSeconds;
    r["set_bytes_per_sample"] = double(set.bytes) / double(setCloud.size());
    if (baselineSeconds > 0.0) {
        r["baseline_hz"] = 1.0 / baselineSeconds;
        r["render_to_baseline"] = baselineSeconds / renderSeconds;
    }
    r["peak_rss_mib"] = peakResidentMiB();
    if (args.has("json")) {
        std::printf("%s\n", r.dump().c_str());
        return 0;
    }
    std::printf("volume        %s, %llu samples (%s, %s), %dx%d, %d repeats, %d threads\n",
                volume->info().name.c_str(), (unsigned long long)cloud->size(),
                methodName(options.method).c_str(), kernelName(options.kernel).c_str(), size.width,
                size.height, repeat, workerCount());
    std::printf("preprocess    %.4f s (median)\n", preprocessSeconds);
    std::printf("render        %.4f s = %.1f Hz (median)\n", renderSeconds, 1.0 / renderSeconds);
    std::printf(
        "set-coded     %.4f s = %.1f Hz decode + render (median), %.2f x the render time; "
        "%.2f bytes a sample\n",
        setSeconds, 1.0 / setSeconds, setSeconds / renderSeconds,
        double(set.bytes) / double(setCloud.size()));
    if (baselineSeconds > 0.0)
        std::printf("bare loop     %.4f s = %.1f Hz; renderer at %.2f x the bare loop\n",
                    baselineSeconds, 1.0 / baselineSeconds, baselineSeconds / renderSeconds);
    std::printf("peak RSS      %.0f MiB\n", peakResidentMiB());
    return 0;
}

}  // namespace mcvr
