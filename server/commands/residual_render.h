#pragma once
// What `render` does with a residual cloud (format version 3): the exact
// X-ray image of its coarse grid plus the signed estimate of its residual
// samples (core/render/residual_film.h), with --samples auto taken as the
// residual analogue of Eq. 17 and the estimated error from both signs'
// counts.

#include <cstdint>

#include "core/cloud/cloud_header.h"
#include "core/render/view.h"
#include "core/util/arg_parser.h"

namespace mcvr {

/// Samples a residual image of `size` needs for one gray level in the worst
/// case (a uniform residual image): Eq. 17 times (D / F)^2.
uint64_t residualSamplesForOneGrayLevel(const CloudHeader& header, ImageSize size,
                                        double brightness);

/// Renders the residual cloud named by the first positional argument as
/// `render` does a plain one; returns the exit code. Throws ArgumentError
/// for options a residual image cannot honour (a mode other than X-ray,
/// --progressive).
int renderResidual(const ArgParser& args);

}  // namespace mcvr
