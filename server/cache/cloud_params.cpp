#include "server/cache/cloud_params.h"

#include <algorithm>
#include <cstdio>

#include "core/cloud/set_chunk.h"
#include "core/render/camera.h"
#include "core/shading/normal_pass.h"
#include "core/util/parse.h"
#include "server/net/query_parameter.h"

namespace mcvr::server {
namespace {

// The shortest spelling that reads back as the same double, so that equal
// precisions and zooms give equal canonical texts.
std::string numberText(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    return text;
}

}  // namespace

std::string CloudParams::canonical() const {
    std::string text = "method=" + methodName(method) + "&kernel=" + kernelName(kernel) +
                       "&samples=" + std::to_string(samples) + "&seed=" + std::to_string(seed) +
                       (normals ? "&normals=1" : "") + "&chunks=" + chunks.toString() +
                       "&coding=" + codingName(coding);
    if (coding != ChunkCoding::Set) return text;
    if (image)
        return text + "&size=" + toString(ImageSize{image->width, image->height}) +
               "&max_zoom=" + numberText(image->maxZoom);
    return text + "&precision=" + numberText(precision);
}

std::vector<std::string> CloudParams::attributes() const {
    if (normals) return {kNormalAttribute};
    return {};
}

PreprocessOptions CloudParams::preprocessOptions(const VolumeInfo& volume) const {
    PreprocessOptions o;
    o.method = method;
    o.kernel = kernel;
    o.samples = samples;
    o.seed = seed;
    o.chunkSamples = chunks.chunkSamples;
    o.chunkSchedule = chunks.schedule;
    o.coding = coding;
    o.precision = image ? precisionForImages(volume, *image) : precision;
    return o;
}

std::string chunkParamsProblem(const CloudParams& params) {
    const auto& sizes = params.chunks.schedule;
    const uint32_t smallest = std::min(
        params.chunks.chunkSamples,
        sizes.empty() ? params.chunks.chunkSamples : *std::min_element(sizes.begin(), sizes.end()));
    if (smallest < kMinRequestChunkSamples)
        return "a chunk of " + std::to_string(smallest) + " samples; chunks hold at least " +
               std::to_string(kMinRequestChunkSamples);
    CloudHeader h;
    h.chunkSamples = params.chunks.chunkSamples;
    h.chunkSchedule = sizes;
    if (params.coding == ChunkCoding::Set) useSetCoding(h, params.precision);
    return chunkLayoutProblem(h);
}

CloudParams parseCloudParams(const std::map<std::string, std::string>& query, uint64_t maxSamples,
                             const std::string& ignored) {
    CloudParams p;
    for (const auto& [key, value] : query) {
        if (key == "method") {
            p.method = parsedParameter(key, [&] { return parseMethod(value); });
        } else if (key == "kernel") {
            p.kernel = parsedParameter(key, [&] { return parseKernel(value); });
        } else if (key == "seed") {
            p.seed = parsedParameter(
                key, [&] { return uint64_t(parseInteger(value, "seed", 0, INT64_MAX)); });
        } else if (key == "samples") {
            p.samples = parsedParameter(key, [&] { return parseCount(value, "samples"); });
            if (p.samples > maxSamples)
                badParameter(key, value + " samples is more than this server's limit of " +
                                      formatCount(maxSamples) + " (--max-samples)");
        } else if (key == "normals") {
            if (value != "0" && value != "1") badParameter(key, "'" + value + "'; expected 0 or 1");
            p.normals = value == "1";
        } else if (key == "chunks") {
            p.chunks = parsedParameter(key, [&] { return ChunkSizes::parse(value, "chunks"); });
        } else if (key == "coding") {
            p.coding = parsedParameter(key, [&] { return parseCoding(value); });
        } else if (key == "precision") {
            p.precision = parsedParameter(key, [&] { return parseNumber(value, "precision"); });
        } else if (key == "size") {
            const ImageSize size = parsedParameter(key, [&] { return parseImageSize(value); });
            p.image = ImageTarget{size.width, size.height, p.image ? p.image->maxZoom : 1.0};
        } else if (key == "max_zoom") {
            const double zoom =
                parsedParameter(key, [&] { return parseNumber(value, "max_zoom"); });
            if (!(zoom >= 1.0) || zoom > 65536.0)
                badParameter(key, "'" + value + "'; expected a zoom from 1 to 65536");
            if (!p.image) p.image = ImageTarget{};
            p.image->maxZoom = zoom;
        } else if (key != ignored) {
            badParameter(key,
                         "unknown; expected samples, method, kernel, seed, normals, chunks, "
                         "coding, precision, size, max_zoom");
        }
    }
    if (query.count("max_zoom") && !query.count("size"))
        badParameter("max_zoom", "needs size=WxH, the images the zoom is of");
    if (query.count("precision") && query.count("size"))
        badParameter("precision", "give precision or size, not both: size derives the precision");
    if (p.coding != ChunkCoding::Set && (query.count("precision") || query.count("size")))
        badParameter(query.count("size") ? "size" : "precision",
                     "a precision is that of set coding; drop it or ask for coding=set");
    if (const std::string problem = chunkParamsProblem(p); !problem.empty())
        badParameter(query.count("precision") ? "precision" : "chunks", problem);
    p.samples = roundedSampleCount(p.method, p.samples);
    return p;
}

CloudHeader cloudIdentity(const VolumeInfo& volume, const std::string& volumeHash,
                          const PreprocessOptions& options,
                          const std::vector<std::string>& attributes) {
    CloudHeader h = cloudHeaderFor(volume, options);
    h.volumeHash = volumeHash;
    h.attributes = attributes;
    return h;
}

}  // namespace mcvr::server
