#include "core/image/image_metrics.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/util/error.h"

namespace mcvr {

namespace {

void checkSizes(size_t image, size_t reference, ImageSize size) {
    const auto n = static_cast<size_t>(size.pixels());
    if (image != n || reference != n)
        throw ArgumentError("image comparison over " + toString(size) + " (" + std::to_string(n) +
                            " pixels) got images of " + std::to_string(image) + " and " +
                            std::to_string(reference) + " values");
}

void checkSamples(uint64_t samples) {
    if (samples == 0)
        throw ArgumentError("Monte Carlo error measures need the number of samples M > 0");
}

template <typename Ref>
double rmsDifference(std::span<const float> image, std::span<const Ref> reference, ImageSize size,
                     double brightness, int levels) {
    checkSizes(image.size(), reference.size(), size);
    const double scale = grayScale(size, brightness, levels);
    double sum = 0.0;
    for (size_t i = 0; i < image.size(); ++i) {
        const double d = double(image[i]) - double(reference[i]);
        sum += d * d;
    }
    return std::sqrt(sum / double(image.size())) * scale;
}

}  // namespace

double rmsDifferenceGray(std::span<const float> image, std::span<const double> reference,
                         ImageSize size, double brightness, int levels) {
    return rmsDifference(image, reference, size, brightness, levels);
}

double rmsDifferenceGray(std::span<const float> image, std::span<const float> reference,
                         ImageSize size, double brightness, int levels) {
    return rmsDifference(image, reference, size, brightness, levels);
}

double meanBiasGray(std::span<const float> image, std::span<const double> reference, ImageSize size,
                    double brightness, int levels) {
    checkSizes(image.size(), reference.size(), size);
    const double scale = grayScale(size, brightness, levels);
    double sum = 0.0;
    for (size_t i = 0; i < image.size(); ++i) sum += double(image[i]) - reference[i];
    return sum / double(image.size()) * scale;
}

std::vector<double> zScores(std::span<const float> image, std::span<const double> reference,
                            uint64_t samples) {
    if (image.size() != reference.size())
        throw ArgumentError("z-scores need images of equal size, got " +
                            std::to_string(image.size()) + " and " +
                            std::to_string(reference.size()) + " values");
    checkSamples(samples);
    const double m = static_cast<double>(samples);
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> z(image.size());
    for (size_t i = 0; i < z.size(); ++i) {
        const double p = reference[i];
        const double d = double(image[i]) - p;
        const double variance = p * (1.0 - p) / m;
        if (variance > 0.0)
            z[i] = d / std::sqrt(variance);
        else
            z[i] = d == 0.0 ? 0.0 : std::copysign(inf, d);
    }
    return z;
}

double fractionWithin(std::span<const double> z, double limit) {
    if (z.empty()) return 1.0;
    size_t within = 0;
    for (double v : z) within += std::abs(v) <= limit ? 1 : 0;
    return double(within) / double(z.size());
}

double predictedRmsGray(std::span<const double> reference, ImageSize size, uint64_t samples,
                        double brightness, int levels) {
    checkSizes(reference.size(), reference.size(), size);
    checkSamples(samples);
    const double scale = grayScale(size, brightness, levels);
    double sum = 0.0;
    for (double p : reference) sum += p * (1.0 - p);
    return std::sqrt(sum / double(reference.size()) / double(samples)) * scale;
}

}  // namespace mcvr
