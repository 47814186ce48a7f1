#include "core/shading/display_brightness.h"

#include <cmath>

namespace mcvr {

double meanSampleWeight(RenderMode mode, const ShadingScene& scene) {
    const DepthCue& cue = scene.depthCue;
    double d = 1.0;
    if (cue.kind == DepthCueKind::Linear) d = 0.5;
    if (cue.kind == DepthCueKind::Exponential && cue.strength > 0.0)
        d = -std::expm1(-2.0 * cue.strength) / (2.0 * cue.strength);
    if (mode != RenderMode::Shaded) return d;
    const double cosine = scene.twoSided ? 0.5 : 0.25;
    glm::dvec3 s = scene.ambient;
    for (const Light& light : scene.lights) s += cosine * light.color;
    return d * (s.r + s.g + s.b) / 3.0;
}

double defaultBrightness(RenderMode mode, const ShadingScene& scene) {
    const double mean = meanSampleWeight(mode, scene);
    return mean > 0.0 ? kDefaultBrightness / mean : kDefaultBrightness;
}

ShadingScene defaultScene(RenderMode mode) {
    ShadingScene s;
    if (mode == RenderMode::Shaded) s.lights = defaultLights();
    if (mode == RenderMode::Depth) s.depthCue.kind = DepthCueKind::Linear;
    return validatedScene(s);
}

}  // namespace mcvr
