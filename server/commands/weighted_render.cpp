#include "server/commands/weighted_render.h"

#include <cstdio>

#include "cli/command_options.h"
#include "core/shading/display_brightness.h"
#include "core/shading/normal_pass.h"
#include "core/util/error.h"

namespace mcvr {

// Without --brightness, the default 1/16 divided by the mean weight: an
// evenly spread image then sits at the grey levels of its X-ray image
// (1/4 for the default lights, 1/8 for the linear cue).
double displayBrightness(const ArgParser& args, const ShadingRequest& request) {
    if (args.has("brightness")) return brightnessOption(args);
    return defaultBrightness(request.mode, request.scene);
}

// The command's own words for a cloud without normals: it names the file
// and the other way to a shaded image.
void checkWeightedRender(const ArgParser& args, const ShadingRequest& request,
                         const PointCloud& cloud) {
    if (args.has("progressive"))
        throw ArgumentError("--progressive writes X-ray frames only; drop it for --mode " +
                            renderModeName(request.mode));
    if (request.mode == RenderMode::Shaded && !cloud.findAttribute(kNormalAttribute))
        throw ArgumentError(args.positionalValue(0) +
                            " has no normals: preprocess with --normals (or render the volume "
                            "itself, which computes them)");
}

void printWeightedRender(const std::string& png, const ShadingRequest& request, const Film& film) {
    const int channels = film.channels();
    const ShadingScene& scene = request.scene;
    std::printf("image        %s (%s, %s, %d channel%s)\n", png.c_str(),
                toString(film.size()).c_str(), renderModeName(request.mode).c_str(), channels,
                channels > 1 ? "s" : "");
    std::printf("weights      %zu light%s, ambient %g %g %g, %s, depth cue %s (k = %g)\n",
                scene.lights.size(), scene.lights.size() == 1 ? "" : "s", scene.ambient.r,
                scene.ambient.g, scene.ambient.b, scene.twoSided ? "two-sided" : "one-sided",
                depthCueName(scene.depthCue.kind).c_str(), scene.depthCue.strength);
    std::printf("samples      %llu\n", (unsigned long long)film.samples());
    std::printf("rms error    %.3f gray levels at B = %g (estimated)\n", film.estimatedRmsGray(),
                film.settings().brightness);
}

}  // namespace mcvr
