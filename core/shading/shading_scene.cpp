#include "core/shading/shading_scene.h"

#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "core/util/error.h"

namespace mcvr {
namespace {

std::string text(const glm::dvec3& v) {
    return std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z);
}

bool nonNegativeFinite(const glm::dvec3& v) {
    for (int c = 0; c < 3; ++c)
        if (!(v[c] >= 0.0) || !std::isfinite(v[c])) return false;
    return true;
}

}  // namespace

std::vector<Light> defaultLights() {
    return {
        {glm::normalize(glm::dvec3(-1.0, 1.0, -1.0)), {1.0, 0.0, 0.0}},
        {glm::normalize(glm::dvec3(1.0, 1.0, -1.0)), {0.0, 1.0, 0.0}},
        {glm::normalize(glm::dvec3(0.0, -std::sqrt(2.0), -1.0)), {0.0, 0.0, 1.0}},
    };
}

ShadingScene validatedScene(ShadingScene scene) {
    for (size_t l = 0; l < scene.lights.size(); ++l) {
        Light& light = scene.lights[l];
        const double length = glm::length(light.direction);
        if (!(length > 0.0) || !std::isfinite(length))
            throw ArgumentError("light " + std::to_string(l + 1) + " has direction (" +
                                text(light.direction) +
                                "): expected a non-zero finite vector toward the light");
        light.direction /= length;
        if (!nonNegativeFinite(light.color))
            throw ArgumentError("light " + std::to_string(l + 1) + " has colour (" +
                                text(light.color) + "): expected three finite numbers >= 0");
    }
    if (!nonNegativeFinite(scene.ambient))
        throw ArgumentError("ambient term (" + text(scene.ambient) +
                            "): expected three finite numbers >= 0");
    validateDepthCue(scene.depthCue);
    return scene;
}

ShadingScene sceneInIndexFrame(ShadingScene scene, const glm::dmat3& axes) {
    const glm::dmat3 toIndex = glm::transpose(axes);
    for (Light& light : scene.lights) light.direction = toIndex * light.direction;
    return scene;
}

}  // namespace mcvr
