#include "protocol/image_query.h"

#include <cmath>

#include "core/image/image_quantization.h"
#include "core/util/parse.h"
#include "protocol/api_error.h"
#include "protocol/cloud_params.h"
#include "protocol/parameter_error.h"

namespace mcvr::protocol {
namespace {

const char* const kParameterNames =
    "width, height, azimuth, elevation, zoom, perspective, distance, mode, samples, method, "
    "brightness, format, residual";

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

void parseOne(ImageQuery& p, const std::string& key, const std::string& value) {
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
    } else if (key == "residual") {
        p.residual = parsedParameter(key, [&] { return parseResidualOrPlain(value, "residual"); });
    } else if (!isDensityParameter(key)) {
        badParameter(key, std::string("unknown; expected ") + kParameterNames + ", " +
                              densityParameterNames());
    }
}

}  // namespace

uint64_t ImageQuery::samplesWanted() const {
    if (samples) return *samples;
    return samplesForOneGrayLevel(size, brightness.value_or(kDefaultBrightness));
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

void checkImageCaps(const ImageQuery& p, const ImageCaps& caps) {
    if (p.size.pixels() > caps.maxPixels)
        badParameter(p.size.width >= p.size.height ? "width" : "height",
                     toString(p.size) + " is " + std::to_string(p.size.pixels()) +
                         " pixels, more than this server's limit of " +
                         std::to_string(caps.maxPixels) + " (--render-max-pixels)");
    if (p.samples && *p.samples < 1) badParameter("samples", "0; expected at least 1 or auto");
    const uint64_t cloud = roundedSampleCount(p.method, caps.cloudSamples);
    if (p.samples && *p.samples > cloud)
        badParameter("samples", std::to_string(*p.samples) + " is more than the " +
                                    std::to_string(cloud) + " samples of the " +
                                    methodName(p.method) +
                                    " cloud images are drawn from (--render-cloud-samples)");
}

ImageQuery parseImageQuery(const Query& query, const std::string& accept, const ImageCaps& caps,
                           const TransferLookup& lookup) {
    ImageQuery p;
    for (const auto& [key, value] : query) parseOne(p, key, value);
    p.density = parseDensityQuery(query, lookup);
    if (!query.count("format") && !trimmed(accept).empty()) {
        const auto format = formatForAccept(accept);
        if (!format)
            throw ApiFailure(ApiError::NotAcceptable,
                             "the Accept header '" + accept +
                                 "' allows none of image/png, image/jpeg, image/x-exr");
        p.format = *format;
    }
    checkImageCaps(p, caps);
    return p;
}

}  // namespace mcvr::protocol
