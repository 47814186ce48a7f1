#pragma once
// What `render --mode shaded|depth` (CONVENTIONS.md, "Shaded and depth-cued
// images") adds to the X-ray render: its brightness, the checks of its
// options against the cloud, and its report. The image itself is a Film
// like any other, written as 8-bit Eq. 15 per channel and, with --float, as
// unquantized float EXR (three channels for shaded).

#include <string>

#include "core/cloud/point_cloud.h"
#include "core/render/film.h"
#include "core/util/arg_parser.h"
#include "cli/shading_options.h"

namespace mcvr {

/// B of Eq. 15: --brightness, else the default 1/16 divided by the mode's
/// mean weight (1/16 for X-ray).
double displayBrightness(const ArgParser& args, const ShadingRequest& request);

/// Throws ArgumentError for --progressive (its frames are X-ray ones) and
/// for a shaded image of a cloud without normals, naming the input.
void checkWeightedRender(const ArgParser& args, const ShadingRequest& request,
                         const PointCloud& cloud);

/// The lines render prints for a weighted image written to `png`, before
/// the timings.
void printWeightedRender(const std::string& png, const ShadingRequest& request, const Film& film);

}  // namespace mcvr
