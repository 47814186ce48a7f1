#include "server/render/render_params.h"

#include "core/image/image_quantization.h"
#include "core/shading/display_brightness.h"
#include "protocol/canonical_text.h"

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
    return c;
}

std::vector<protocol::CloudParams> imageClouds(const RenderLimits& limits) {
    std::vector<protocol::CloudParams> clouds;
    for (SamplingMethod method :
         {SamplingMethod::MonteCarlo, SamplingMethod::QuasiMonteCarlo, SamplingMethod::Hybrid})
        for (RenderMode mode : {RenderMode::XRay, RenderMode::Shaded}) {
            RenderParams p;
            p.method = method;
            p.mode = mode;
            clouds.push_back(p.cloud(limits));
        }
    return clouds;
}

std::string RenderParams::canonical(uint64_t samplesUsed) const {
    std::string s = "size=" + toString(size) + "&azimuth=" + canonicalNumber(view.azimuthDeg) +
                    "&elevation=" + canonicalNumber(view.elevationDeg) +
                    "&zoom=" + canonicalNumber(view.zoom);
    if (view.panX != 0.0 || view.panY != 0.0)
        s += "&pan=" + canonicalNumber(view.panX) + "," + canonicalNumber(view.panY);
    if (view.perspective)
        s += "&perspective=" + canonicalNumber(view.fovDeg) +
             "&distance=" + canonicalNumber(view.distance);
    return s + "&mode=" + renderModeName(mode) + "&samples=" + std::to_string(samplesUsed) +
           "&method=" + methodName(method) + "&brightness=" + canonicalNumber(displayBrightness()) +
           "&format=" + formatExtension(format);
}

protocol::ImageCaps imageCaps(const RenderLimits& limits) {
    return {limits.maxPixels, limits.cloudSamples, limits.iiifSize};
}

RenderParams parseRenderParams(const protocol::Query& query, const std::string& accept,
                               const RenderLimits& limits, const protocol::TransferLookup& lookup) {
    return {protocol::parseImageQuery(query, accept, imageCaps(limits), lookup)};
}

}  // namespace mcvr::server
