#include "cli/command_options.h"

#include <cstdio>
#include <sstream>

#include "core/image/image_quantization.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/util/split_text.h"
#include "core/volume/density_choice.h"

namespace mcvr {
void addVolumeOptions(ArgParser& args) {
    args.options({
        {"dims", "NXxNYxNZ", "dimensions of a headerless raw volume"},
        {"type", "TYPE", "sample type of a raw volume: uint8, int16, uint16, float, ..."},
        {"spacing", "SX,SY,SZ", "voxel spacing of a raw volume in millimetres", "1,1,1"},
    });
    args.flag("big-endian", "raw samples are big-endian");
    args.option("header-bytes", "N", "bytes to skip before the samples of a raw volume", "0");
    args.flag("clamp-negative", "map negative samples to 0 instead of refusing the volume");
    addDensityOptions(args);
}

void addDensityOptions(ArgParser& args, const std::string& windowOption) {
    std::string presets;
    for (const WindowPreset& p : windowPresets())
        presets += std::string(presets.empty() ? "" : ", ") + p.name + " " + formatNumber(p.low()) +
                   ".." + formatNumber(p.high());
    args.options({
        {"rescale", "SLOPE,INTERCEPT",
         "values from stored samples: SLOPE * stored + INTERCEPT (after the file's own rescale, "
         "which DICOM and NIfTI files carry)"},
        {"density", "hu|values",
         "hu: the values are Hounsfield units, mapped to linear attenuation mu = mu_water (1 + "
         "HU/1000), 0 at and below --hu-floor (plastimatch drr's mapping)",
         "values"},
        {"mu-water", "MU", "with --density hu: the attenuation of water, per mm",
         formatNumber(kMuWater)},
        {"hu-floor", "HU", "with --density hu: Hounsfield units at and below which mu is 0",
         formatNumber(kHuFloor)},
        {windowOption, "LOW,HIGH|PRESET",
         "density 0 at and below LOW, a ramp to 1 at HIGH, 1 above; CT presets (HU): " + presets},
        {"tf", "FILE.json",
         "a piecewise-linear transfer function from values to densities: {\"points\": [[VALUE, "
         "DENSITY], ...]}"},
    });
}

DensityMapping densityOptions(const ArgParser& args, const std::string& windowOption) {
    const auto given = [&](const std::string& name) {
        return args.has(name) ? std::optional<std::string>(args.get(name)) : std::nullopt;
    };
    DensityChoice c;
    c.density = given("density");
    c.window = given(windowOption);
    if (args.has("tf")) c.table = readTransferFunction(args.get("tf"));
    c.rescale = given("rescale");
    c.muWater = given("mu-water");
    c.huFloor = given("hu-floor");
    DensityNames names;
    names.window = "--" + windowOption;
    return chooseDensity(c, names);
}

VolumeOpenOptions volumeOptions(const ArgParser& args) {
    VolumeOpenOptions options;
    options.clampNegative = args.has("clamp-negative");
    options.density = densityOptions(args);
    if (!args.has("dims") && !args.has("type")) return options;
    if (!args.has("dims") || !args.has("type"))
        throw ArgumentError("a raw volume needs both --dims NXxNYxNZ and --type TYPE");
    RawLayout raw;
    const auto dims = splitText(args.get("dims"), "x,");
    if (dims.size() != 3) throw ArgumentError("--dims: '" + args.get("dims") + "' is not NXxNYxNZ");
    for (int a = 0; a < 3; ++a)
        raw.dims[size_t(a)] = parseInteger(dims[size_t(a)], "--dims", 1, 1 << 24);
    raw.type = parseScalarType(args.get("type"));
    const auto spacing = splitText(args.get("spacing"), "x,");
    if (spacing.size() != 3)
        throw ArgumentError("--spacing: '" + args.get("spacing") + "' is not SX,SY,SZ");
    for (int a = 0; a < 3; ++a) {
        raw.spacing[a] = parseNumber(spacing[size_t(a)], "--spacing");
        if (!(raw.spacing[a] > 0.0)) throw ArgumentError("--spacing must be positive");
    }
    raw.bigEndian = args.has("big-endian");
    raw.headerBytes = parseInteger(args.get("header-bytes"), "--header-bytes", 0, int64_t(1) << 40);
    options.raw = raw;
    return options;
}

void addMethodOptions(ArgParser& args) {
    args.options({
        {"method", "mc|qmc|hybrid", "sampling method (Sec. 3, 6, 7 of the paper)", "mc"},
        {"kernel", "tent|box|bspline", "reconstruction kernel", "tent"},
        {"seed", "N", "random seed (Monte Carlo and hybrid offsets)", std::to_string(kDefaultSeed)},
    });
}

void methodOptions(const ArgParser& args, PreprocessOptions& o) {
    o.method = parseMethod(args.get("method"));
    o.kernel = parseKernel(args.get("kernel"));
    o.seed =
        uint64_t(parseInteger(args.get("seed"), "--seed", 0, std::numeric_limits<int64_t>::max()));
}

void addSamplingOptions(ArgParser& args) {
    addMethodOptions(args);
    args.flag("float32", "store positions as 32-bit floats instead of 16-bit fixed point");
    args.option("chunk", "N", "samples per chunk of the cloud file", "64K");
}

PreprocessOptions samplingOptions(const ArgParser& args, uint64_t samples) {
    PreprocessOptions o;
    methodOptions(args, o);
    o.positions = args.has("float32") ? PositionEncoding::Float32 : PositionEncoding::UNorm16;
    const uint64_t chunk = parseCount(args.get("chunk"), "--chunk");
    if (chunk > (uint64_t(1) << 24)) throw ArgumentError("--chunk: at most 16M samples per chunk");
    o.chunkSamples = uint32_t(chunk);
    o.samples = roundedWithNote(o.method, samples);
    return o;
}

void addViewOptions(ArgParser& args, const std::string& defaultSize,
                    const std::string& defaultAzimuth, const std::string& defaultElevation) {
    args.options({
        {"size", "WxH", "image size in pixels", defaultSize},
        {"azimuth", "DEG", "turn of the view about world +y", defaultAzimuth},
        {"elevation", "DEG", "tilt of the view toward +y", defaultElevation},
        {"zoom", "Z", "magnification; the window is 2R/Z wide", "1"},
        {"perspective", "FOV_DEG", "perspective projection with this vertical field of view"},
        {"distance", "D", "perspective camera distance in units of R", "3"},
        {"pan", "X,Y", "move the window along image right and up, in units of R", "0,0"},
    });
}

ViewParams viewOptions(const ArgParser& args) {
    ViewParams v;
    v.azimuthDeg = parseNumber(args.get("azimuth"), "--azimuth");
    v.elevationDeg = parseNumber(args.get("elevation"), "--elevation");
    v.zoom = parseNumber(args.get("zoom"), "--zoom");
    if (!(v.zoom > 0.0)) throw ArgumentError("--zoom must be positive");
    const auto pan = splitText(args.get("pan"), ",");
    if (pan.size() != 2) throw ArgumentError("--pan: '" + args.get("pan") + "' is not X,Y");
    v.panX = parseNumber(pan[0], "--pan");
    v.panY = parseNumber(pan[1], "--pan");
    if (auto fov = args.find("perspective")) {
        v.perspective = true;
        v.fovDeg = parseNumber(*fov, "--perspective");
        v.distance = parseNumber(args.get("distance"), "--distance");
    }
    return v;
}

ImageSize sizeOption(const ArgParser& args) {
    return parseImageSize(args.get("size"));
}

void addBrightnessOption(ArgParser& args) {
    args.option("brightness", "B", "brightness of the 8-bit image (Eq. 15)", "1/16");
}

double brightnessOption(const ArgParser& args) {
    const double b = parseNumber(args.get("brightness"), "--brightness");
    if (!(b > 0.0)) throw ArgumentError("--brightness must be positive");
    return b;
}

bool isCloudPath(const std::string& path) {
    return path.size() >= 5 && path.compare(path.size() - 5, 5, ".mcpc") == 0;
}

uint64_t roundedWithNote(SamplingMethod method, uint64_t requested) {
    const uint64_t rounded = roundedSampleCount(method, requested);
    if (rounded != requested)
        std::fprintf(
            stderr, "note: %s clouds have 2^m - 1 samples: %llu samples requested, %llu used\n",
            methodName(method).c_str(), (unsigned long long)requested, (unsigned long long)rounded);
    return rounded;
}

}  // namespace mcvr
