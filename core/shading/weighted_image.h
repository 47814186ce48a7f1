#pragma once
// The shaded or depth-cued image of a cloud prefix, made the one way every
// tool makes it: the whole prefix in one Film::addSamples. Its float
// partial sums depend on how the samples are split, so the offline
// renderer, the server's image endpoint and the streaming client all
// render a prefix this way to give the same bits.

#include <cstdint>

#include "core/cloud/point_cloud.h"
#include "core/render/camera.h"
#include "core/render/weighted_accumulator.h"
#include "core/shading/render_mode.h"
#include "core/shading/shading_scene.h"

namespace mcvr {

/// The weighted image (1 channel for depth, 3 for shaded) of the first
/// `samples` samples of `cloud` (all of them when `samples` exceeds its
/// size). Throws ArgumentError for X-ray mode and for a shaded image of a
/// cloud without normals.
WeightedAccumulator weightedImage(const PointCloud& cloud, uint64_t samples, const Camera& camera,
                                  RenderMode mode, const ShadingScene& scene);

}  // namespace mcvr
