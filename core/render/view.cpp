#include "core/render/view.h"

#include <charconv>
#include <cmath>

#include "core/util/error.h"

namespace mcvr {
namespace {

int parseSide(const std::string& text, const char* first, const char* last) {
    int value = 0;
    const auto [end, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || end != last || value < 1 || value > kMaxImageSide)
        throw ArgumentError("image size '" + text + "': expected WIDTHxHEIGHT with whole numbers " +
                            "from 1 to " + std::to_string(kMaxImageSide) + ", e.g. 512x512");
    return value;
}

}  // namespace

ImageSize parseImageSize(const std::string& text) {
    const size_t x = text.find_first_of("xX");
    if (x == std::string::npos)
        throw ArgumentError("image size '" + text + "': expected WIDTHxHEIGHT, e.g. 512x512");
    const char* s = text.data();
    return {parseSide(text, s, s + x), parseSide(text, s + x + 1, s + text.size())};
}

std::string toString(ImageSize size) {
    return std::to_string(size.width) + "x" + std::to_string(size.height);
}

void checkView(const ViewParams& view, ImageSize size) {
    if (size.width < 1 || size.height < 1 || size.width > kMaxImageSide ||
        size.height > kMaxImageSide)
        throw ArgumentError("image size " + toString(size) + ": each side must be from 1 to " +
                            std::to_string(kMaxImageSide) + " pixels");
    if (!(view.zoom > 0.0) || !std::isfinite(view.zoom))
        throw ArgumentError("zoom " + std::to_string(view.zoom) +
                            ": expected a finite number > 0 (1 frames the whole volume)");
    if (!std::isfinite(view.azimuthDeg) || !std::isfinite(view.elevationDeg))
        throw ArgumentError("azimuth and elevation must be finite numbers of degrees");
    if (!std::isfinite(view.panX) || !std::isfinite(view.panY))
        throw ArgumentError("pan must be finite numbers (units of the bounding radius)");
    if (!view.perspective) return;
    if (!(view.fovDeg > 0.0 && view.fovDeg < 180.0))
        throw ArgumentError("field of view " + std::to_string(view.fovDeg) +
                            " degrees: expected more than 0 and less than 180");
    if (!(view.distance > 0.0) || !std::isfinite(view.distance))
        throw ArgumentError("camera distance " + std::to_string(view.distance) +
                            ": expected a finite number > 0 in units of the bounding radius "
                            "(> 1 keeps the eye outside the volume)");
}

}  // namespace mcvr
