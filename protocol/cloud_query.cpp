#include "protocol/cloud_query.h"

#include "core/render/view.h"
#include "core/util/parse.h"
#include "protocol/parameter_error.h"

namespace mcvr::protocol {

namespace {

// One parameter of a cloud query into `p`; false for a key it does not know.
// Named references rather than a structured binding at the call: clang
// before 16 cannot capture a binding in the lambdas below.
bool readCloudParameter(CloudParams& p, const std::string& key, const std::string& value,
                        uint64_t maxSamples) {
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
    } else if (key == "residual") {
        p.residual = parsedParameter(key, [&] { return parseResidual(value, "residual"); });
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
        const double zoom = parsedParameter(key, [&] { return parseNumber(value, "max_zoom"); });
        if (!(zoom >= 1.0) || zoom > 65536.0)
            badParameter(key, "'" + value + "'; expected a zoom from 1 to 65536");
        if (!p.image) p.image = ImageTarget{};
        p.image->maxZoom = zoom;
    } else {
        return false;
    }
    return true;
}

// The parameters that are valid alone but not together.
void checkCloudCombination(const Query& query, const CloudParams& p) {
    if (query.count("max_zoom") && !query.count("size"))
        badParameter("max_zoom", "needs size=WxH, the images the zoom is of");
    if (query.count("precision") && query.count("size"))
        badParameter("precision", "give precision or size, not both: size derives the precision");
    if (p.coding != ChunkCoding::Set && (query.count("precision") || query.count("size")))
        badParameter(query.count("size") ? "size" : "precision",
                     "a precision is that of set coding; drop it or ask for coding=set");
    if (const std::string problem = residualParamsProblem(p); !problem.empty())
        badParameter("residual", problem);
    if (const std::string problem = chunkParamsProblem(p); !problem.empty())
        badParameter(query.count("precision") ? "precision" : "chunks", problem);
}

}  // namespace

CloudParams parseCloudQuery(const Query& query, uint64_t maxSamples, const TransferLookup& lookup,
                            const std::string& ignored) {
    CloudParams p;
    for (const auto& entry : query) {
        const std::string& key = entry.first;
        const std::string& value = entry.second;
        if (!readCloudParameter(p, key, value, maxSamples) && key != ignored &&
            !isDensityParameter(key))
            badParameter(key, std::string("unknown; expected samples, method, kernel, seed, "
                                          "normals, residual, chunks, coding, precision, size, "
                                          "max_zoom, ") +
                                  densityParameterNames());
    }
    p.density = parseDensityQuery(query, lookup);
    checkCloudCombination(query, p);
    return rounded(p);
}

bool parseBuildFlag(const Query& query) {
    auto it = query.find("build");
    if (it == query.end()) return true;
    if (it->second == "1" || it->second == "true") return true;
    if (it->second == "0" || it->second == "false") return false;
    badParameter("build", "'" + it->second + "'; expected 1, 0, true or false");
}

}  // namespace mcvr::protocol
