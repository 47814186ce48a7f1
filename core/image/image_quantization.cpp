#include "core/image/image_quantization.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/render/accumulator.h"
#include "core/util/error.h"

namespace mcvr {

namespace {

void checkDisplay(double brightness, int levels) {
    if (!(brightness > 0.0) || !std::isfinite(brightness))
        throw ArgumentError("brightness " + std::to_string(brightness) +
                            ": expected a finite number > 0 (the default is 1/16)");
    if (levels < 2 || levels > 256)
        throw ArgumentError("gray levels " + std::to_string(levels) +
                            ": expected 2 to 256 for an 8-bit image");
}

void checkPixels(size_t values, ImageSize size, const char* what) {
    if (static_cast<int64_t>(values) != size.pixels())
        throw ArgumentError(std::string(what) + " holds " + std::to_string(values) +
                            " values but a " + toString(size) + " image has " +
                            std::to_string(size.pixels()) + " pixels");
}

uint8_t level(double scaledIntensity, int levels) {
    // The negated comparison sends NaN to 0 as well.
    if (!(scaledIntensity > 0.0)) return 0;
    const double q = std::floor(scaledIntensity);
    return static_cast<uint8_t>(q >= levels - 1 ? levels - 1 : q);
}

}  // namespace

double grayScale(ImageSize size, double brightness, int levels) {
    checkDisplay(brightness, levels);
    return double(levels) * double(size.pixels()) * brightness;
}

std::vector<uint8_t> quantize(std::span<const float> intensity, ImageSize size, double brightness,
                              int levels) {
    checkPixels(intensity.size(), size, "intensity image");
    const double scale = grayScale(size, brightness, levels);
    std::vector<uint8_t> out(intensity.size());
    for (size_t i = 0; i < out.size(); ++i) out[i] = level(scale * intensity[i], levels);
    return out;
}

std::vector<uint8_t> quantize(const Accumulator& acc, double brightness, int levels) {
    const double scale = grayScale(acc.size(), brightness, levels);
    const auto counts = acc.counts();
    std::vector<uint8_t> out(counts.size(), 0);
    if (acc.total() == 0) return out;
    // When L W H B is a whole number (B = 1/16) scale * count is an exact
    // integer below 2^53, and one correctly rounded division by M cannot
    // cross an integer: the floor is that of the exact quotient.
    const double m = static_cast<double>(acc.total());
    for (size_t i = 0; i < out.size(); ++i) out[i] = level(scale * counts[i] / m, levels);
    return out;
}

double binomialSum(const Accumulator& acc) {
    if (acc.total() == 0) return 0.0;
    const double m = static_cast<double>(acc.total());
    double sum = 0.0;
    for (uint32_t c : acc.counts()) {
        const double i = c / m;
        sum += i * (1.0 - i);
    }
    return sum;
}

double estimatedRmsGray(const Accumulator& acc, double brightness, int levels) {
    const double scale = grayScale(acc.size(), brightness, levels);
    if (acc.total() == 0) return std::numeric_limits<double>::infinity();
    const double m = static_cast<double>(acc.total());
    return std::sqrt(binomialSum(acc) / double(acc.counts().size()) / m) * scale;
}

uint64_t samplesForOneGrayLevel(ImageSize size, double brightness, int levels) {
    checkDisplay(brightness, levels);
    // (1/n - 1/n^2) n^2 = n - 1 exactly; writing it so avoids two roundings.
    const double bl = brightness * levels;
    return static_cast<uint64_t>(std::ceil(double(size.pixels() - 1) * bl * bl));
}

}  // namespace mcvr
