#pragma once
// The shading factor of CONVENTIONS.md: per colour channel c,
// s_c = a_c + sum_l C_l,c max(0, n . w_l), or |n . w_l| when two-sided. A
// sample without a normal (zero gradient) gets the ambient term alone.

#include <optional>

#include <glm/vec3.hpp>

#include "core/shading/shading_scene.h"

namespace mcvr {

/// (s_R, s_G, s_B) for the unit normal `n` (nullopt: no normal) in `scene`,
/// whose light directions must be unit vectors (validatedScene).
glm::dvec3 lambertShading(const ShadingScene& scene, const std::optional<glm::dvec3>& n);

}  // namespace mcvr
