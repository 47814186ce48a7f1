#pragma once
// The brightness a weighted (shaded or depth-cued) image is shown at when
// none is asked for: the default 1/16 divided by the mean sample weight, so
// that an evenly spread image sits at the gray levels of its X-ray image.
// The offline renderer and the server's image endpoint share it, so their
// default images agree.

#include "core/image/image_quantization.h"
#include "core/shading/render_mode.h"
#include "core/shading/shading_scene.h"

namespace mcvr {

/// The mean weight s d of samples spread evenly over depth, with normals
/// spread evenly over the sphere: max(0, n . w) averages 1/4 (|n . w| 1/2),
/// the linear cue 1/2 and the exponential one (1 - exp(-2k)) / 2k over t in
/// [-1, 1]. Shading counts only in shaded mode.
double meanSampleWeight(RenderMode mode, const ShadingScene& scene);

/// kDefaultBrightness / meanSampleWeight(), or kDefaultBrightness when the
/// mean weight is 0 (1/16 for X-ray, 1/4 for the default lights, 1/8 for a
/// linear cue).
double defaultBrightness(RenderMode mode, const ShadingScene& scene);

/// The scene of a mode when none is given: the default lights for shaded
/// images, the linear depth cue for depth-cued ones, nothing for X-ray.
ShadingScene defaultScene(RenderMode mode);

}  // namespace mcvr
