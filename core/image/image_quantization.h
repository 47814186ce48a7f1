#pragma once
// The paper's display mapping (Eq. 15), the error an image carries by its own
// counts (Eq. 13) and the sample budget that keeps that error under one gray
// level (Eq. 17). All gray-level figures use the same scale L * W * H * B.

#include <cstdint>
#include <span>
#include <vector>

#include "core/render/camera.h"

namespace mcvr {

class Accumulator;

/// Default brightness B of Eq. 15: a fully framed volume's average pixel,
/// I = 1 / (W H), maps to L B = 16 of 256 gray levels.
constexpr double kDefaultBrightness = 1.0 / 16.0;
constexpr int kDefaultLevels = 256;

/// L * W * H * B: gray levels per unit of normalized intensity. Throws
/// ArgumentError for brightness <= 0 or levels outside 2 .. 256.
double grayScale(ImageSize size, double brightness = kDefaultBrightness,
                 int levels = kDefaultLevels);

/// Eq. 15: Q = min(L - 1, floor(L W H B I)) per pixel (negative or NaN I give 0).
/// Throws ArgumentError when `intensity` does not hold W * H values.
std::vector<uint8_t> quantize(std::span<const float> intensity, ImageSize size,
                              double brightness = kDefaultBrightness, int levels = kDefaultLevels);
/// Eq. 15 from the counts themselves, free of the float rounding of I.
std::vector<uint8_t> quantize(const Accumulator& acc, double brightness = kDefaultBrightness,
                              int levels = kDefaultLevels);

/// The sum over the pixels of I (1 - I), which over M is the sum of their
/// estimated variances (Eq. 13); 0 while M = 0.
double binomialSum(const Accumulator& acc);

/// The image's estimated RMS error in gray levels: sqrt(mean_uv I (1 - I) / M)
/// * L W H B, the per-pixel variance of Eq. 13 with I standing in for p.
/// Infinite while M = 0.
double estimatedRmsGray(const Accumulator& acc, double brightness = kDefaultBrightness,
                        int levels = kDefaultLevels);

/// Eq. 17: the smallest M with (1/(WH) - 1/(WH)^2) (WH)^2 B^2 L^2 <= M, i.e.
/// ceil((WH - 1) B^2 L^2): enough samples for the worst case (a uniform image)
/// to stay within one gray level of RMS error.
uint64_t samplesForOneGrayLevel(ImageSize size, double brightness = kDefaultBrightness,
                                int levels = kDefaultLevels);

/// The normalized intensity I = value / M of each pixel from its count or
/// weight sum over `samples` draws; 0 everywhere before the first draw.
template <class T>
std::vector<float> intensityOf(std::span<const T> perPixel, uint64_t samples) {
    std::vector<float> out(perPixel.size(), 0.0f);
    if (samples == 0) return out;
    const double m = static_cast<double>(samples);
    for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(perPixel[i] / m);
    return out;
}

}  // namespace mcvr
