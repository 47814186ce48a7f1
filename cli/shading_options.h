#pragma once
// The command-line options of shaded, depth-cued and surface-enhanced
// rendering (CONVENTIONS.md, "Shaded and depth-cued images"), declared once
// for preprocess and render so that both spell and document them the same.

#include <functional>
#include <string>

#include "core/cloud/point_cloud.h"
#include "core/sampling/preprocess.h"
#include "core/shading/render_mode.h"
#include "core/shading/shading_scene.h"
#include "core/util/arg_parser.h"

namespace mcvr {

/// --normals, --surface-enhance: what preprocess adds for shading.
void addShadedSamplingOptions(ArgParser& args);

/// Shading extras of a preprocessing run.
struct ShadedSampling {
    bool normals = false;
    bool surfaceEnhance = false;
};
ShadedSampling shadedSamplingOptions(const ArgParser& args);

/// preprocess(), or preprocessSurfaceEnhanced(), then addNormals() against
/// the same volume when asked for. options.progress sees the phases "scan"
/// and "sample" and then "normals", with fractions that keep growing.
PointCloud preprocessForShading(SlabSource& volume, const PreprocessOptions& options,
                                const ShadedSampling& shading);

/// render's options: --mode, --light (repeatable), --ambient, --two-sided,
/// --depth-cue, --depth-strength, --scene, --surface-enhance.
void addShadingOptions(ArgParser& args);

/// The image render is asked for.
struct ShadingRequest {
    RenderMode mode = RenderMode::XRay;
    ShadingScene scene;  ///< validated; lights only for shaded, a cue only if asked for
};

/// Parses the options: the scene file first, then each command-line option
/// over it; the default lights when none are given. Throws ArgumentError
/// for malformed values and for options the mode does not use (lights
/// outside shaded mode, a depth cue in X-ray mode, --surface-enhance with a
/// cloud as input).
ShadingRequest shadingOptions(const ArgParser& args);

/// How render samples a VOLUME given as its input: surface-enhanced when
/// asked for, with normals (computed in memory) for shaded mode.
PointCloud preprocessForRender(const ArgParser& args, SlabSource& volume,
                               const PreprocessOptions& options);

}  // namespace mcvr
