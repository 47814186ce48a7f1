#include "server/commands/weighted_render.h"

#include <chrono>
#include <cstdio>

#include "cli/command_options.h"
#include "cli/shading_options.h"
#include "core/render/image_io.h"
#include "core/render/weighted_accumulator.h"
#include "core/shading/display_brightness.h"
#include "core/shading/normal_pass.h"
#include "core/shading/weighted_image.h"
#include "core/util/error.h"

namespace mcvr {
namespace {

// Without --brightness, the default 1/16 divided by the mean weight: an
// evenly spread image then sits at the grey levels of its X-ray image
// (1/4 for the default lights, 1/8 for the linear cue).
double displayBrightness(const ArgParser& args, const ShadingRequest& r) {
    if (args.has("brightness")) return brightnessOption(args);
    return defaultBrightness(r.mode, r.scene);
}

// The command's own words for a cloud without normals: it names the file
// and the other way to a shaded image.
void requireNormals(const ArgParser& args, const PointCloud& cloud) {
    if (!cloud.findAttribute(kNormalAttribute))
        throw ArgumentError(args.positionalValue(0) +
                            " has no normals: preprocess with --normals (or render the volume "
                            "itself, which computes them)");
}

}  // namespace

bool isWeightedMode(const ArgParser& args) {
    // Parses every shading option, so that one the mode does not use is an
    // error in X-ray mode too.
    return shadingOptions(args).mode != RenderMode::XRay;
}

int renderWeighted(const ArgParser& args, const PointCloud& cloud, ImageSize size,
                   double loadSeconds) {
    const ShadingRequest request = shadingOptions(args);
    if (args.has("progressive"))
        throw ArgumentError("--progressive writes X-ray frames only; drop it for --mode " +
                            renderModeName(request.mode));
    const double brightness = displayBrightness(args, request);
    const int channels = renderModeChannels(request.mode);
    if (request.mode == RenderMode::Shaded) requireNormals(args, cloud);
    const Camera camera(cloud.header().volume, viewOptions(args), size);
    const auto start = std::chrono::steady_clock::now();
    const WeightedAccumulator acc =
        weightedImage(cloud, cloud.size(), camera, request.mode, request.scene);
    const double renderSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string png = args.get("output");
    writeImage8(png, quantize(acc, brightness), size, channels);
    if (auto exr = args.find("float")) writeImageFloat(*exr, acc.intensity(), size, channels);

    std::printf("image        %s (%s, %s, %d channel%s)\n", png.c_str(), toString(size).c_str(),
                renderModeName(request.mode).c_str(), channels, channels > 1 ? "s" : "");
    std::printf("weights      %zu light%s, ambient %g %g %g, %s, depth cue %s (k = %g)\n",
                request.scene.lights.size(), request.scene.lights.size() == 1 ? "" : "s",
                request.scene.ambient.r, request.scene.ambient.g, request.scene.ambient.b,
                request.scene.twoSided ? "two-sided" : "one-sided",
                depthCueName(request.scene.depthCue.kind).c_str(), request.scene.depthCue.strength);
    std::printf("samples      %llu\n", (unsigned long long)acc.total());
    std::printf("rms error    %.3f gray levels at B = %g (estimated)\n",
                estimatedRmsGray(acc, brightness), brightness);
    std::printf("load         %.3f s\n", loadSeconds);
    std::printf("render       %.3f s\n", renderSeconds);
    return 0;
}

}  // namespace mcvr
