#include "protocol/iiif_request.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/parse.h"
#include "core/util/split_text.h"
#include "protocol/api_error.h"
#include "protocol/parameter_error.h"

namespace mcvr::protocol {
namespace {

struct Rect {
    double x, y, w, h;
};

double numberIn(const std::string& part, const std::string& what) {
    const double v = parsedParameter(what, [&] { return parseNumber(part, what); });
    if (!std::isfinite(v) || v < 0.0) badParameter(what, "'" + part + "' is not a number >= 0");
    return v;
}

int wholeIn(const std::string& part, const std::string& what) {
    return int(parsedParameter(what, [&] { return parseInteger(part, what, 1, kMaxImageSide); }));
}

Rect parseRegion(const std::string& text, double full) {
    if (text == "full" || text == "square") return {0, 0, full, full};  // the full image is square
    const bool pct = text.rfind("pct:", 0) == 0;
    const auto parts = splitText(pct ? text.substr(4) : text, ",");
    if (parts.size() != 4)
        badParameter("region", "'" + text + "'; expected full, square, x,y,w,h or pct:x,y,w,h");
    double v[4];
    for (int i = 0; i < 4; ++i) {
        v[i] = numberIn(parts[size_t(i)], "region");
        if (!pct && v[i] != std::floor(v[i]))
            badParameter("region", "'" + text + "': pixel regions are whole numbers");
        if (pct) v[i] *= full / 100.0;
    }
    // A region reaching past the image is cut at its edge (IIIF 3.0, 4.1).
    Rect r{v[0], v[1], std::min(v[2], full - v[0]), std::min(v[3], full - v[1])};
    if (!(r.w > 0.0) || !(r.h > 0.0))
        badParameter("region", "'" + text + "' holds no pixel of the " + std::to_string(int(full)) +
                                   "x" + std::to_string(int(full)) + " full image");
    return r;
}

ImageSize parseSize(const std::string& text, const Rect& r, const ImageCaps& caps) {
    const bool up = !text.empty() && text[0] == '^';
    const std::string s = up ? text.substr(1) : text;
    auto rounded = [](double v) { return std::max(1, int(std::lround(v))); };
    double w = 0, h = 0;
    if (s == "max") {
        const double area = r.w * r.h, most = double(caps.maxPixels);
        const double scale = area > most || up ? std::sqrt(most / area) : 1.0;
        w = r.w * scale;
        h = r.h * scale;
    } else if (s.rfind("pct:", 0) == 0) {
        const double n = numberIn(s.substr(4), "size");
        w = r.w * n / 100.0;
        h = r.h * n / 100.0;
    } else {
        const bool fit = !s.empty() && s[0] == '!';
        const auto parts = splitText(fit ? s.substr(1) : s, ",");
        if (parts.size() != 2 || (parts[0].empty() && parts[1].empty()) ||
            (fit && (parts[0].empty() || parts[1].empty())))
            badParameter("size", "'" + text + "'; expected max, w,, ,h, w,h, !w,h or pct:n");
        const double pw = parts[0].empty() ? 0.0 : wholeIn(parts[0], "size");
        const double ph = parts[1].empty() ? 0.0 : wholeIn(parts[1], "size");
        const double scale = fit ? std::min(pw / r.w, ph / r.h) : 0.0;
        w = fit ? r.w * scale : pw > 0 ? pw : ph * r.w / r.h;
        h = fit ? r.h * scale : ph > 0 ? ph : pw * r.h / r.w;
    }
    const ImageSize out{rounded(w), rounded(h)};
    if (!up && (out.width > rounded(r.w) || out.height > rounded(r.h)))
        badParameter("size", "'" + text + "' is larger than the region (" + toString(out) +
                                 "): ask for upscaling with '^" + text + "'");
    if (out.width > kMaxImageSide || out.height > kMaxImageSide || out.pixels() > caps.maxPixels)
        badParameter("size", toString(out) + " is more than this server's limit of " +
                                 std::to_string(caps.maxPixels) + " pixels");
    // One scale for both axes: the renderer's pixels are square.
    if (std::abs(r.w / out.width * out.height - r.h) > r.w / out.width)
        badParameter("size", "'" + text + "' would distort the region; give w, or ,h instead");
    return out;
}

}  // namespace

IiifIdentifier parseIiifIdentifier(const std::string& id) {
    const auto parts = splitText(id, ",");
    auto fail = [&] {
        throw ApiFailure(ApiError::BadIdentifier,
                         "'" + id +
                             "' is not an image identifier: expected VOLUME,AZIMUTH,ELEVATION "
                             "(degrees), e.g. engine,30,10");
    };
    if (parts.size() != 3 || parts[0].empty()) fail();
    IiifIdentifier r;
    r.volume = parts[0];
    try {
        r.azimuthDeg = parseNumber(parts[1], "azimuth");
        r.elevationDeg = parseNumber(parts[2], "elevation");
    } catch (const Error&) {
        fail();
    }
    if (!std::isfinite(r.azimuthDeg) || !std::isfinite(r.elevationDeg)) fail();
    return r;
}

ImageQuery iiifImageQuery(const IiifIdentifier& id, const std::string& region,
                          const std::string& size, const std::string& rotation,
                          const std::string& qualityFormat, const ImageCaps& caps) {
    const double full = caps.iiifSize;
    const Rect r = parseRegion(region, full);
    ImageQuery p;
    p.size = parseSize(size, r, caps);
    if (rotation != "0")
        badParameter("rotation", "'" + rotation + "'; this server renders rotation 0 only");
    const size_t dot = qualityFormat.rfind('.');
    const std::string quality = qualityFormat.substr(0, dot);
    const std::string format = dot == std::string::npos ? "" : qualityFormat.substr(dot + 1);
    if (quality == "color")
        p.mode = RenderMode::Shaded;
    else if (quality != "default" && quality != "gray")
        badParameter("quality", "'" + quality + "'; expected default, color or gray");
    if (format == "png")
        p.format = ImageFormat::Png;
    else if (format == "jpg")
        p.format = ImageFormat::Jpeg;
    else
        badParameter("format", "'" + format + "'; expected png or jpg");

    const double s = r.w / p.size.width;  // full-image pixels per output pixel
    const double cx = r.x + 0.5 * p.size.width * s, cy = r.y + 0.5 * p.size.height * s;
    p.view.azimuthDeg = id.azimuthDeg;
    p.view.elevationDeg = id.elevationDeg;
    p.view.zoom = full / (std::min(p.size.width, p.size.height) * s);
    p.view.panX = (cx - 0.5 * full) * 2.0 / full;
    p.view.panY = (0.5 * full - cy) * 2.0 / full;
    checkImageCaps(p, caps);
    return p;
}

nlohmann::json iiifInfo(const std::string& serviceId, const ImageCaps& caps) {
    const int full = caps.iiifSize;
    nlohmann::json sizes = nlohmann::json::array(), scales = nlohmann::json::array();
    for (int f = 1; full / f >= 64; f *= 2) {
        sizes.insert(sizes.begin(),
                     nlohmann::json::object({{"width", full / f}, {"height", full / f}}));
        scales.push_back(f);
    }
    return {{"@context", "http://iiif.io/api/image/3/context.json"},
            {"id", serviceId},
            {"type", "ImageService3"},
            {"protocol", "http://iiif.io/api/image"},
            {"profile", "level1"},
            {"width", full},
            {"height", full},
            {"maxArea", caps.maxPixels},
            {"sizes", sizes},
            {"tiles", nlohmann::json::array({nlohmann::json::object(
                          {{"width", std::min(full, 256)}, {"scaleFactors", scales}})})},
            {"extraQualities", {"color", "gray"}},
            {"extraFeatures",
             {"regionByPct", "regionSquare", "sizeByPct", "sizeByConfinedWh", "sizeByWh",
              "sizeUpscaling"}}};
}

}  // namespace mcvr::protocol
