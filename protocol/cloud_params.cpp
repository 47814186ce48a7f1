#include "protocol/cloud_params.h"

#include <algorithm>

#include "core/cloud/sample_attribute.h"
#include "core/cloud/set_chunk.h"
#include "core/sampling/coarse_grid.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "protocol/canonical_text.h"

namespace mcvr::protocol {

std::vector<std::string> CloudParams::attributes() const {
    if (normals) return {kNormalAttribute};
    return {};
}

std::string CloudParams::canonical() const {
    std::string text = "method=" + methodName(method) + "&kernel=" + kernelName(kernel) +
                       "&samples=" + std::to_string(samples) + "&seed=" + std::to_string(seed) +
                       (normals ? "&normals=1" : "") +
                       (residual ? "&residual=" + residualText(residual) : "") +
                       "&chunks=" + chunks.toString() + "&coding=" + codingName(coding);
    if (coding == ChunkCoding::Set && image)
        text += "&size=" + std::to_string(image->width) + "x" + std::to_string(image->height) +
                "&max_zoom=" + canonicalNumber(image->maxZoom);
    else if (coding == ChunkCoding::Set)
        text += "&precision=" + canonicalNumber(precision);
    if (!density.isIdentity()) text += "&density=" + identityText(density);
    return text;
}

std::string residualText(int residual) {
    return residual == CloudParams::kAutoResidual ? "auto" : std::to_string(residual);
}

int parseResidual(const std::string& text, const std::string& what) {
    if (text == "auto") return CloudParams::kAutoResidual;
    const int64_t k = parseInteger(text, what, 2, 8);
    if (!isResidualFactor(int(k)))
        throw ArgumentError(what + " " + text + ": expected a coarse factor of 2, 4 or 8, or auto");
    return int(k);
}

int parseResidualOrPlain(const std::string& text, const std::string& what) {
    if (text == "0") return 0;
    try {
        return parseResidual(text, what);
    } catch (const ArgumentError&) {
        throw ArgumentError(what + " " + text +
                            ": expected 0 (the plain cloud), 2, 4 or 8 (the residual cloud of "
                            "that coarse factor) or auto");
    }
}

std::string residualParamsProblem(const CloudParams& params) {
    if (params.residual == 0) return "";
    if (params.residual != CloudParams::kAutoResidual && !isResidualFactor(params.residual))
        return "a coarse factor of " + std::to_string(params.residual) + "; expected 2, 4 or 8";
    if (params.kernel != KernelType::Tent)
        return "a residual cloud needs the tent kernel, not " + kernelName(params.kernel);
    if (params.normals) return "a residual cloud makes X-ray images only and has no normals";
    return "";
}

CloudParams rounded(CloudParams params) {
    params.samples = roundedSampleCount(params.method, params.samples);
    return params;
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

}  // namespace mcvr::protocol
