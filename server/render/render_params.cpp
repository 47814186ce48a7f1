#include "server/render/render_params.h"

#include <cmath>
#include <cstdio>

#include "core/render/image_quantization.h"
#include "core/shading/display_brightness.h"
#include "core/util/parse.h"
#include "server/net/query_parameter.h"

namespace mcvr::server {
namespace {

const char* const kParameterNames =
    "width, height, azimuth, elevation, zoom, perspective, distance, mode, samples, method, "
    "brightness, format";

// %.17g: distinct doubles give distinct text, and "30" and "30.0" the same.
std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

double finiteNumber(const std::string& name, const std::string& value) {
    const double v = parsedParameter(name, [&] { return parseNumber(value, name); });
    if (!std::isfinite(v)) badParameter(name, "'" + value + "' is not a finite number");
    return v;
}

double positiveNumber(const std::string& name, const std::string& value) {
    const double v = finiteNumber(name, value);
    if (!(v > 0.0)) badParameter(name, "'" + value + "'; expected a number above 0");
    return v;
}

int side(const std::string& name, const std::string& value) {
    return int(parsedParameter(name, [&] { return parseInteger(value, name, 1, kMaxImageSide); }));
}

ImageFormat formatNamed(const std::string& name) {
    if (name == "png") return ImageFormat::Png;
    if (name == "jpg" || name == "jpeg") return ImageFormat::Jpeg;
    if (name == "exr") return ImageFormat::Exr;
    badParameter("format", "'" + name + "'; expected png, jpeg (jpg) or exr");
}

std::string_view trimmed(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

std::optional<ImageFormat> mediaFormat(std::string_view type) {
    if (type == "image/png" || type == "image/*" || type == "*/*") return ImageFormat::Png;
    if (type == "image/jpeg") return ImageFormat::Jpeg;
    if (type == "image/x-exr" || type == "image/exr") return ImageFormat::Exr;
    return std::nullopt;
}

// q of one media range ("image/png;q=0.5"): 1 when not given, 0 when malformed.
double quality(std::string_view params) {
    const size_t at = params.find("q=");
    if (at == std::string_view::npos) return 1.0;
    try {
        return std::stod(std::string(params.substr(at + 2)));
    } catch (const std::exception&) {
        return 0.0;
    }
}

void parseOne(RenderParams& p, const std::string& key, const std::string& value) {
    if (key == "width") {
        p.size.width = side(key, value);
    } else if (key == "height") {
        p.size.height = side(key, value);
    } else if (key == "azimuth") {
        p.view.azimuthDeg = finiteNumber(key, value);
    } else if (key == "elevation") {
        p.view.elevationDeg = finiteNumber(key, value);
    } else if (key == "zoom") {
        p.view.zoom = positiveNumber(key, value);
    } else if (key == "perspective") {
        p.view.perspective = true;
        p.view.fovDeg = positiveNumber(key, value);
        if (p.view.fovDeg >= 180.0)
            badParameter(key, "'" + value + "' degrees; expected a field of view in (0, 180)");
    } else if (key == "distance") {
        p.view.distance = positiveNumber(key, value);
    } else if (key == "mode") {
        p.mode = parsedParameter(key, [&] { return parseRenderMode(value); });
    } else if (key == "samples") {
        if (value != "auto")
            p.samples = parsedParameter(key, [&] { return parseCount(value, key); });
    } else if (key == "method") {
        p.method = parsedParameter(key, [&] { return parseMethod(value); });
    } else if (key == "brightness") {
        p.brightness = positiveNumber(key, value);
    } else if (key == "format") {
        p.format = formatNamed(value);
    } else {
        badParameter(key, std::string("unknown; expected ") + kParameterNames);
    }
}

}  // namespace

ShadingScene RenderParams::scene() const {
    return defaultScene(mode);
}

double RenderParams::displayBrightness() const {
    if (brightness) return *brightness;
    return defaultBrightness(mode, scene());
}

uint64_t RenderParams::samplesWanted() const {
    if (samples) return *samples;
    return samplesForOneGrayLevel(size, brightness.value_or(kDefaultBrightness));
}

CloudParams RenderParams::cloud(const RenderLimits& limits) const {
    CloudParams c;
    c.method = method;
    c.samples = roundedSampleCount(method, limits.cloudSamples);
    c.normals = mode == RenderMode::Shaded;
    // IIIF regions zoom far past the quarter-voxel cells of the stream's
    // set-coded clouds: images are drawn from 16-bit positions.
    c.coding = ChunkCoding::Plain;
    c.chunks = ChunkSizes::parse("64K", "chunks");
    return c;
}

std::string RenderParams::canonical(uint64_t samplesUsed) const {
    std::string s = "size=" + toString(size) + "&azimuth=" + number(view.azimuthDeg) +
                    "&elevation=" + number(view.elevationDeg) + "&zoom=" + number(view.zoom);
    if (view.panX != 0.0 || view.panY != 0.0)
        s += "&pan=" + number(view.panX) + "," + number(view.panY);
    if (view.perspective)
        s += "&perspective=" + number(view.fovDeg) + "&distance=" + number(view.distance);
    return s + "&mode=" + renderModeName(mode) + "&samples=" + std::to_string(samplesUsed) +
           "&method=" + methodName(method) + "&brightness=" + number(displayBrightness()) +
           "&format=" + formatExtension(format);
}

std::optional<ImageFormat> formatForAccept(const std::string& accept) {
    std::optional<ImageFormat> best;
    double bestQ = 0.0;
    size_t begin = 0;
    while (begin <= accept.size()) {
        size_t end = accept.find(',', begin);
        if (end == std::string::npos) end = accept.size();
        const std::string_view item = trimmed(std::string_view(accept).substr(begin, end - begin));
        const size_t semicolon = item.find(';');
        const auto format = mediaFormat(trimmed(item.substr(0, semicolon)));
        const double q =
            semicolon == std::string_view::npos ? 1.0 : quality(item.substr(semicolon));
        if (format && q > bestQ) {
            best = format;
            bestQ = q;
        }
        begin = end + 1;
    }
    return best;
}

void checkRenderLimits(const RenderParams& p, const RenderLimits& limits) {
    if (p.size.pixels() > limits.maxPixels)
        badParameter(p.size.width >= p.size.height ? "width" : "height",
                     toString(p.size) + " is " + std::to_string(p.size.pixels()) +
                         " pixels, more than this server's limit of " +
                         std::to_string(limits.maxPixels) + " (--render-max-pixels)");
    if (p.samples && *p.samples < 1) badParameter("samples", "0; expected at least 1 or auto");
    const uint64_t cloud = roundedSampleCount(p.method, limits.cloudSamples);
    if (p.samples && *p.samples > cloud)
        badParameter("samples", std::to_string(*p.samples) + " is more than the " +
                                    std::to_string(cloud) + " samples of the " +
                                    methodName(p.method) +
                                    " cloud images are drawn from (--render-cloud-samples)");
}

RenderParams parseRenderParams(const std::map<std::string, std::string>& query,
                               const std::string& accept, const RenderLimits& limits) {
    RenderParams p;
    for (const auto& [key, value] : query) parseOne(p, key, value);
    if (!query.count("format") && !trimmed(accept).empty()) {
        const auto format = formatForAccept(accept);
        if (!format)
            throw HttpError(beast_http::status::not_acceptable, "not_acceptable",
                            "the Accept header '" + accept +
                                "' allows none of image/png, image/jpeg, image/x-exr");
        p.format = *format;
    }
    checkRenderLimits(p, limits);
    return p;
}

}  // namespace mcvr::server
