#include "cli/shading_options.h"

#include <vector>

#include "cli/command_options.h"
#include "core/shading/normal_pass.h"
#include "core/shading/scene_file.h"
#include "core/shading/surface_enhancement.h"
#include "core/util/error.h"
#include "core/util/parse.h"

namespace mcvr {
namespace {

std::vector<double> numbers(const std::string& text, const std::string& option, size_t count) {
    std::vector<double> values;
    size_t start = 0;
    while (true) {
        const size_t comma = text.find(',', start);
        values.push_back(parseNumber(text.substr(start, comma - start), option));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (values.size() != count)
        throw ArgumentError(option + ": '" + text + "' has " + std::to_string(values.size()) +
                            " numbers; expected " + std::to_string(count) + " separated by commas");
    return values;
}

Light lightOption(const std::string& text) {
    const std::vector<double> v = numbers(text, "--light", 6);
    return {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
}

void refuseUnused(const ArgParser& args, RenderMode mode) {
    if (mode != RenderMode::Shaded)
        for (const char* name : {"light", "ambient", "two-sided"})
            if (args.has(name))
                throw ArgumentError(std::string("--") + name +
                                    " lights a shaded image: add --mode shaded (the mode is " +
                                    renderModeName(mode) + ")");
    if (mode == RenderMode::XRay)
        for (const char* name : {"depth-cue", "depth-strength", "scene"})
            if (args.has(name))
                throw ArgumentError(std::string("--") + name +
                                    " needs --mode depth or --mode shaded (X-ray images count "
                                    "samples unweighted)");
}

}  // namespace

void addShadedSamplingOptions(ArgParser& args) {
    args.flag("normals", "store a 16-bit normal per sample, for shaded rendering");
    args.flag("surface-enhance",
              "draw samples from the reconstructed gradient magnitude instead of the density, so "
              "that they gather near iso-surfaces");
}

ShadedSampling shadedSamplingOptions(const ArgParser& args) {
    return {args.has("normals"), args.has("surface-enhance")};
}

PointCloud preprocessForShading(SlabSource& volume, const PreprocessOptions& options,
                                const ShadedSampling& shading) {
    // Sampling takes the first 60 % of the progress when normals follow.
    const double share = shading.normals ? 0.6 : 1.0;
    PreprocessOptions sampling = options;
    if (options.progress)
        sampling.progress = [&](const std::string& phase, double f) {
            options.progress(phase, phase == "scan" ? f : share * f);
        };
    PointCloud cloud = shading.surfaceEnhance ? preprocessSurfaceEnhanced(volume, sampling)
                                              : preprocess(volume, sampling);
    if (!shading.normals) return cloud;
    NormalPassOptions normals;
    normals.slabBytes = options.slabBytes;
    if (options.progress)
        normals.progress = [&](double f) { options.progress("normals", share + (1 - share) * f); };
    addNormals(cloud, volume, normals);
    return cloud;
}

void addShadingOptions(ArgParser& args) {
    args.options({
        {"mode", "xray|shaded|depth",
         "xray counts samples; depth weights them by the depth cue (one channel); shaded "
         "by Lambertian lights and the cue (R, G, B). Without --brightness, weighted images use "
         "1/16 over the mean weight (1/4 for the default lights, 1/8 for a linear cue)",
         "xray"},
        {"light", "DX,DY,DZ,R,G,B",
         "a directional light: world-space direction toward it and its colour; repeat for "
         "more (default: red from (-1,1,-1), green from (1,1,-1), blue from (0,-1.41,-1))"},
        {"ambient", "R,G,B", "ambient term added to every sample's shading (default none)"},
    });
    args.flag("two-sided", "light both sides of a surface: |n . w| instead of max(0, n . w)");
    args.options({
        {"depth-cue", "linear|exp|off",
         "weight by depth t in [-1, 1] (near to far): (1 - t) / 2, or exp(-k (t + 1)); "
         "default off, linear for --mode depth"},
        {"depth-strength", "K", "k of the exponential depth cue", "1"},
        {"scene", "FILE.json",
         "lights, ambient, twoSided and depthCue from a JSON file (options given here "
         "override it)"},
    });
    args.flag("surface-enhance",
              "sample a VOLUME input by its gradient magnitude (see preprocess)");
}

ShadingRequest shadingOptions(const ArgParser& args) {
    ShadingRequest r;
    r.mode = parseRenderMode(args.get("mode"));
    refuseUnused(args, r.mode);
    if (args.has("surface-enhance") && isCloudPath(args.positionalValue(0)))
        throw ArgumentError("--surface-enhance chooses how a VOLUME is sampled; " +
                            args.positionalValue(0) +
                            " is a cloud (preprocess it with --surface-enhance instead)");
    r.scene.lights = defaultLights();
    if (auto file = args.find("scene")) r.scene = readSceneFile(*file);
    if (const auto lights = args.all("light"); !lights.empty()) {
        r.scene.lights.clear();
        for (const std::string& text : lights) r.scene.lights.push_back(lightOption(text));
    }
    if (auto ambient = args.find("ambient")) {
        const std::vector<double> a = numbers(*ambient, "--ambient", 3);
        r.scene.ambient = {a[0], a[1], a[2]};
    }
    if (args.has("two-sided")) r.scene.twoSided = true;
    if (auto cue = args.find("depth-cue")) r.scene.depthCue.kind = parseDepthCueKind(*cue);
    if (args.has("depth-strength"))
        r.scene.depthCue.strength = parseNumber(args.get("depth-strength"), "--depth-strength");
    if (r.mode == RenderMode::Depth && !args.has("depth-cue") &&
        r.scene.depthCue.kind == DepthCueKind::Off && !args.has("scene"))
        r.scene.depthCue.kind = DepthCueKind::Linear;
    if (r.mode == RenderMode::Depth && r.scene.depthCue.kind == DepthCueKind::Off)
        throw ArgumentError(
            "--mode depth weights samples by a depth cue: give --depth-cue linear "
            "or exp (with the cue off the image is --mode xray)");
    if (r.mode != RenderMode::Shaded) r.scene.lights.clear();
    r.scene = validatedScene(r.scene);
    return r;
}

PointCloud preprocessForRender(const ArgParser& args, SlabSource& volume,
                               const PreprocessOptions& options) {
    // Parsed before sampling, so that a bad option fails before the work.
    ShadedSampling s;
    s.surfaceEnhance = args.has("surface-enhance");
    s.normals = shadingOptions(args).mode == RenderMode::Shaded;
    return preprocessForShading(volume, options, s);
}

}  // namespace mcvr
