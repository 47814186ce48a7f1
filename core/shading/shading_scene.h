#pragma once
// The lighting a shaded image is rendered under (CONVENTIONS.md, "Shaded and
// depth-cued images"): coloured directional lights, an optional ambient
// term, one- or two-sided Lambertian shading and a depth cue. A scene is
// view-independent: light directions are in world space.

#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "core/shading/depth_cue.h"

namespace mcvr {

/// A directional light: `direction` is the unit world-space vector from a
/// sample toward the light, `color` its (R, G, B) intensity.
struct Light {
    glm::dvec3 direction{0.0, 0.0, -1.0};
    glm::dvec3 color{1.0};
};

struct ShadingScene {
    std::vector<Light> lights;
    glm::dvec3 ambient{0.0};  ///< a_c, added to every sample; 0 unless asked for
    bool twoSided = false;    ///< |n . w| instead of max(0, n . w)
    DepthCue depthCue;
};

/// The default lights, after the paper's red, green and blue ones: each of
/// unit colour, all 54.7 degrees off the default view axis on the camera's
/// side (toward -z), red from the upper left (-1, 1, -1), green from the upper
/// right (1, 1, -1), blue from below (0, -sqrt 2, -1), each normalized.
std::vector<Light> defaultLights();

/// The scene with normalized light directions. Throws ArgumentError for a
/// zero or non-finite direction, a negative or non-finite colour or ambient
/// term, or a bad depth cue.
ShadingScene validatedScene(ShadingScene scene);

/// The scene with its light directions, given in the patient's world,
/// turned into the index-aligned frame of a volume with patient axes
/// `axes` (VolumeInfo::axes), where its normals are: n . w is the same in
/// both frames. The scene itself for index-aligned axes.
ShadingScene sceneInIndexFrame(ShadingScene scene, const glm::dmat3& axes);

}  // namespace mcvr
