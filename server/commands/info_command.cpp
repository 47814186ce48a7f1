// mcvr-server info (CLOUD.mcpc | VOLUME): what a cloud or a volume holds,
// checking every chunk's CRC or scanning every sample on the way.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cloud_layout_options.h"
#include "cli/command_options.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/coarse_section.h"
#include "core/image/image_quantization.h"
#include "core/util/parse.h"
#include "core/volume/volume_hash.h"
#include "core/volume/volume_stats.h"
#include "core/volume_io/patient_axes.h"
#include "server/commands/commands.h"

namespace mcvr {
namespace {

void printChunkLayout(const CloudHeader& h) {
    if (h.chunkCoding == ChunkCoding::Set) {
        const glm::dvec3 cell = h.precision * h.volume.spacing;
        std::printf(
            "coding       set: cells of %s voxel (%g x %g x %g mm), sorted along a Morton "
            "curve, Rice-coded gaps\n",
            precisionText(h.precision).c_str(), cell.x, cell.y, cell.z);
    } else {
        std::printf("coding       plain: positions in generation order\n");
    }
    std::string sizes;
    for (const uint32_t n : h.chunkSchedule) sizes += formatCount(n) + ", ";
    std::printf("chunk sizes  %s%s%s each\n", sizes.c_str(), sizes.empty() ? "" : "then ",
                formatCount(h.chunkSamples).c_str());
}

struct ChunkSize {
    uint32_t samples = 0;
    uint64_t bytes = 0;  ///< framed, magic to CRC
};

// Every chunk's bytes per sample when there are few, else a summary for each
// chunk size: how many, the range and the median.
void printBytesPerSample(const std::vector<ChunkSize>& chunks) {
    auto perSample = [](const ChunkSize& c) { return double(c.bytes) / std::max(1u, c.samples); };
    if (chunks.size() <= 12) {
        for (size_t i = 0; i < chunks.size(); ++i)
            std::printf("chunk %-6zu %9u samples, %6.3f bytes per sample\n", i, chunks[i].samples,
                        perSample(chunks[i]));
        return;
    }
    std::map<uint32_t, std::vector<double>> bySize;
    for (const ChunkSize& c : chunks) bySize[c.samples].push_back(perSample(c));
    for (auto& [samples, values] : bySize) {
        std::sort(values.begin(), values.end());
        std::printf("chunks of %-4s %zu: %.3f to %.3f bytes per sample, median %.3f\n",
                    formatCount(samples).c_str(), values.size(), values.front(), values.back(),
                    values[values.size() / 2]);
    }
}

// The patient axes where the file gives them.
void printAxes(const VolumeInfo& v) {
    if (isIndexAligned(v.axes))
        std::printf("axes         index-aligned (no orientation, or i, j, k along L, P, S)\n");
    else
        std::printf("axes         %s (patient LPS)\n", describeAxes(v.axes).c_str());
}

// The file's own rescale and the density mapping, where there are any.
void printMapping(const VolumeInfo& v) {
    if (!v.rescale.isIdentity())
        std::printf("rescale      value = %s * stored + %s (the file's own)\n",
                    formatNumber(v.rescale.slope).c_str(),
                    formatNumber(v.rescale.intercept).c_str());
    if (!v.density.isIdentity()) std::printf("density      %s\n", v.density.describe().c_str());
}

// K, D/F and the coarse grid's section, and what one gray level at 512^2
// takes (Eq. 17, and its residual analogue Eq. 17 (D/F)^2) in samples and in
// bytes, at the bytes a sample this cloud's chunks take.
void printResidual(const CloudHeader& h, const CoarseGrid& coarse, double bytesPerSample) {
    const ResidualFields& r = *h.residual;
    const double share = r.residualMass() / r.densityMass;
    const size_t section = encodeCoarseSection(h, coarse).size();
    std::printf("residual     K = %d (%s means), D/F = %.3f (D+ %.4g, D- %.4g, F %.4g)\n", r.factor,
                r.fit.c_str(), share, r.positiveMass, r.negativeMass, r.densityMass);
    std::printf("coarse grid  %lldx%lldx%lld knots, section %zu bytes\n", (long long)coarse.dims[0],
                (long long)coarse.dims[1], (long long)coarse.dims[2], section);
    const uint64_t plain = samplesForOneGrayLevel({512, 512});
    const uint64_t residual = uint64_t(std::ceil(double(plain) * share * share));
    std::printf(
        "one gray     at 512^2 needs %s residual samples, %.1f MB with the coarse grid "
        "(a plain cloud %s samples, %.1f MB)\n",
        formatCount(residual).c_str(), (double(residual) * bytesPerSample + double(section)) / 1e6,
        formatCount(plain).c_str(), double(plain) * bytesPerSample / 1e6);
}

int cloudInfo(const std::string& path) {
    CloudReader reader{std::filesystem::path(path)};
    const CloudHeader& h = reader.header();
    const VolumeInfo& v = h.volume;
    std::printf("cloud        %s\n", path.c_str());
    std::printf("id           %s (format version %d)\n", h.contentHash().c_str(), h.formatVersion);
    std::printf("volume       %s, %lldx%lldx%lld, spacing %g %g %g, hash %s\n", v.name.c_str(),
                (long long)v.dims[0], (long long)v.dims[1], (long long)v.dims[2], v.spacing.x,
                v.spacing.y, v.spacing.z, h.volumeHash.c_str());
    printAxes(v);
    printMapping(v);
    std::printf("sampling     %s, %s kernel, seed %llu, sampler revision %u%s\n",
                methodName(h.method).c_str(), kernelName(h.kernel).c_str(),
                (unsigned long long)h.seed, h.samplerRevision,
                h.samplerRevision == 0 ? " (not recorded)" : "");
    std::printf("positions    %s over [%g, %g] x [%g, %g] x [%g, %g] voxels\n",
                encodingName(h.positions).c_str(), h.frame.lo.x, h.frame.hi.x, h.frame.lo.y,
                h.frame.hi.y, h.frame.lo.z, h.frame.hi.z);
    std::string attributes;
    for (const auto& a : h.attributes) attributes += (attributes.empty() ? "" : ", ") + a;
    std::printf("attributes   %s\n", attributes.empty() ? "none" : attributes.c_str());
    std::printf("header       %s\n", nlohmann::json(h).dump().c_str());
    printChunkLayout(h);
    std::vector<ChunkSize> chunks;
    DecodedChunk chunk;
    uint64_t smallest = UINT64_MAX, largest = 0;
    while (reader.next(chunk)) {
        smallest = std::min<uint64_t>(smallest, chunk.count);
        largest = std::max<uint64_t>(largest, chunk.count);
        chunks.push_back({chunk.count, reader.lastChunkBytes()});
    }
    const auto bytes = std::filesystem::file_size(path);
    if (h.residual) {
        uint64_t chunkBytes = 0;
        for (const ChunkSize& c : chunks) chunkBytes += c.bytes;
        printResidual(h, *reader.coarse(),
                      double(chunkBytes) / double(std::max<uint64_t>(reader.samplesRead(), 1)));
    }
    std::printf("chunks       %llu (%llu to %llu samples), every CRC valid\n",
                (unsigned long long)reader.chunksRead(),
                (unsigned long long)(reader.chunksRead() ? smallest : 0),
                (unsigned long long)largest);
    std::printf("samples      %llu readable of %llu\n", (unsigned long long)reader.samplesRead(),
                (unsigned long long)reader.header().sampleCount);
    std::printf("file         %llu bytes, %.2f bytes per sample\n", (unsigned long long)bytes,
                double(bytes) / double(std::max<uint64_t>(reader.samplesRead(), 1)));
    printBytesPerSample(chunks);
    if (reader.truncated()) std::printf("warning      %s\n", reader.warning().c_str());
    return 0;
}

int volumeInfo(const std::string& path, const VolumeOpenOptions& options) {
    auto volume = openVolume(path, options);
    const VolumeInfo& v = volume->info();
    VolumeStats values;
    const VolumeStats stats = scanVolume(*volume, &values);
    std::printf("volume       %s\n", v.path.c_str());
    std::printf("name         %s\n", v.name.c_str());
    std::printf("dims         %lld %lld %lld (%lld voxels)\n", (long long)v.dims[0],
                (long long)v.dims[1], (long long)v.dims[2], (long long)v.voxelCount());
    std::printf("spacing      %g %g %g\n", v.spacing.x, v.spacing.y, v.spacing.z);
    std::printf("type         %s\n", scalarName(v.type).c_str());
    printAxes(v);
    printMapping(v);
    if (!v.density.isIdentity())
        std::printf("values       %g .. %g, mean %.3f\n", double(values.min), double(values.max),
                    values.sum / double(v.voxelCount()));
    std::printf("range        %g .. %g, mean %.3f, %lld non-zero voxels (%.1f %%)\n",
                double(stats.min), double(stats.max), stats.sum / double(v.voxelCount()),
                (long long)stats.nonZero, 100.0 * double(stats.nonZero) / double(v.voxelCount()));
    std::printf("hash         %s\n", hashVolume(*volume).c_str());
    for (int side : {256, 512, 1024})
        std::printf("Eq. 17       %llu samples for one gray level at %dx%d, B = 1/16\n",
                    (unsigned long long)samplesForOneGrayLevel({side, side}), side, side);
    return 0;
}

}  // namespace

int runInfo(int argc, char** argv) {
    ArgParser args("mcvr-server info (CLOUD.mcpc | VOLUME) [options]",
                   "Prints a cloud's header and chunk summary (checking every CRC), or a volume's\n"
                   "geometry, value range and content hash.");
    args.positional("INPUT", "a point cloud (.mcpc) or a volume");
    addVolumeOptions(args);
    if (!args.parse(argc, argv)) return 0;
    const std::string input = args.positionalValue(0);
    return isCloudPath(input) ? cloudInfo(input) : volumeInfo(input, volumeOptions(args));
}

}  // namespace mcvr
