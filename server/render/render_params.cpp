#include "server/render/render_params.h"

#include <algorithm>

#include "core/image/image_quantization.h"
#include "core/shading/display_brightness.h"
#include "protocol/canonical_text.h"
#include "protocol/parameter_error.h"
#include "protocol/stop_rule.h"

namespace mcvr::server {

using protocol::canonicalNumber;

ShadingScene RenderParams::scene() const {
    return defaultScene(mode);
}

double RenderParams::displayBrightness() const {
    if (brightness) return *brightness;
    return defaultBrightness(mode, scene());
}

protocol::CloudParams RenderParams::cloud(const RenderLimits& limits) const {
    protocol::CloudParams c;
    c.method = method;
    c.samples = roundedSampleCount(method, limits.cloudSamples);
    c.normals = mode == RenderMode::Shaded;
    // IIIF regions zoom far past the quarter-voxel cells of the stream's
    // set-coded clouds: images are drawn from 16-bit positions.
    c.coding = ChunkCoding::Plain;
    c.chunks = ChunkSizes::parse("64K", "chunks");
    c.density = density;
    if (mode == RenderMode::XRay) c.residual = residual.value_or(limits.residual);
    return c;
}

std::optional<uint64_t> RenderParams::knownSamples(const protocol::CloudParams& cloud) const {
    if (cloud.residual != 0 && !samples) return std::nullopt;
    return std::min(samplesWanted(), cloud.samples);
}

uint64_t RenderParams::samplesFor(const CloudHeader& header) const {
    if (samples) return std::min(*samples, header.sampleCount);
    const protocol::TargetErrorStop oneLevel{1.0, size.width, size.height,
                                             brightness.value_or(kDefaultBrightness)};
    return std::min(protocol::sampleBudget(oneLevel, header), header.sampleCount);
}

std::vector<protocol::CloudParams> imageClouds(const RenderLimits& limits) {
    std::vector<protocol::CloudParams> clouds;
    for (SamplingMethod method :
         {SamplingMethod::MonteCarlo, SamplingMethod::QuasiMonteCarlo, SamplingMethod::Hybrid}) {
        RenderParams p;
        p.method = method;
        for (int residual : {0, 2, 4, 8, protocol::CloudParams::kAutoResidual}) {
            p.residual = residual;
            clouds.push_back(p.cloud(limits));
        }
        p.mode = RenderMode::Shaded;
        clouds.push_back(p.cloud(limits));
    }
    return clouds;
}

std::string RenderParams::canonical(std::optional<uint64_t> samplesUsed) const {
    std::string s = "size=" + toString(size) + "&azimuth=" + canonicalNumber(view.azimuthDeg) +
                    "&elevation=" + canonicalNumber(view.elevationDeg) +
                    "&zoom=" + canonicalNumber(view.zoom);
    if (view.panX != 0.0 || view.panY != 0.0)
        s += "&pan=" + canonicalNumber(view.panX) + "," + canonicalNumber(view.panY);
    if (view.perspective)
        s += "&perspective=" + canonicalNumber(view.fovDeg) +
             "&distance=" + canonicalNumber(view.distance);
    return s + "&mode=" + renderModeName(mode) +
           "&samples=" + (samplesUsed ? std::to_string(*samplesUsed) : "auto") +
           "&method=" + methodName(method) + "&brightness=" + canonicalNumber(displayBrightness()) +
           "&format=" + formatExtension(format);
}

protocol::ImageCaps imageCaps(const RenderLimits& limits) {
    return {limits.maxPixels, limits.cloudSamples, limits.iiifSize};
}

RenderParams parseRenderParams(const protocol::Query& query, const std::string& accept,
                               const RenderLimits& limits, const protocol::TransferLookup& lookup) {
    RenderParams p{protocol::parseImageQuery(query, accept, imageCaps(limits), lookup)};
    if (p.mode != RenderMode::XRay && p.residual.value_or(0) != 0)
        protocol::badParameter(
            "residual", protocol::residualText(*p.residual) +
                            " with mode=" + renderModeName(p.mode) +
                            ": a residual cloud makes X-ray images only (its coarse part would "
                            "need the mode's weights applied exactly); drop residual or ask for "
                            "residual=0 for this mode");
    return p;
}

}  // namespace mcvr::server
