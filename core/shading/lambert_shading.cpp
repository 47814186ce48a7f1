#include "core/shading/lambert_shading.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace mcvr {

glm::dvec3 lambertShading(const ShadingScene& scene, const std::optional<glm::dvec3>& n) {
    glm::dvec3 s = scene.ambient;
    if (!n) return s;
    for (const Light& light : scene.lights) {
        const double cosine = glm::dot(*n, light.direction);
        s += light.color * (scene.twoSided ? std::abs(cosine) : std::max(0.0, cosine));
    }
    return s;
}

}  // namespace mcvr
