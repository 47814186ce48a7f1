#pragma once
// render --mode shaded|depth: the weighted image of a cloud (CONVENTIONS.md,
// "Shaded and depth-cued images"), written as 8-bit Eq. 15 per channel and,
// with --float, as unquantized float EXR (three channels for shaded).

#include "core/cloud/point_cloud.h"
#include "core/render/camera.h"
#include "core/util/arg_parser.h"

namespace mcvr {

/// Whether the command line asks for a weighted (shaded or depth-cued) image;
/// throws ArgumentError as shadingOptions() does.
bool isWeightedMode(const ArgParser& args);

/// Renders `cloud` as the command line asks, writes the images and prints
/// what render prints for X-ray images; returns the exit code. Throws
/// ArgumentError for a shaded image of a cloud without normals.
int renderWeighted(const ArgParser& args, const PointCloud& cloud, ImageSize size,
                   double loadSeconds);

}  // namespace mcvr
