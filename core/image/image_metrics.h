#pragma once
// Error measures between a rendered intensity image and a reference, shared
// by tests and command-line tools. Gray-level figures use the scale of Eq. 15,
// L * W * H * B, so that "1" means one display level.

#include <cstdint>
#include <span>
#include <vector>

#include "core/image/image_quantization.h"
#include "core/render/camera.h"

namespace mcvr {

/// sqrt(mean (I - p)^2) * L W H B. Throws ArgumentError when either image
/// does not hold W * H values.
double rmsDifferenceGray(std::span<const float> image, std::span<const double> reference,
                         ImageSize size, double brightness = kDefaultBrightness,
                         int levels = kDefaultLevels);
/// The same between two float images (two renderings, or a reference read from EXR).
double rmsDifferenceGray(std::span<const float> image, std::span<const float> reference,
                         ImageSize size, double brightness = kDefaultBrightness,
                         int levels = kDefaultLevels);

/// mean (I - p) * L W H B: a systematic offset, which Monte Carlo noise
/// averages away.
double meanBiasGray(std::span<const float> image, std::span<const double> reference, ImageSize size,
                    double brightness = kDefaultBrightness, int levels = kDefaultLevels);

/// z = (I - p) / sqrt(p (1 - p) / M) per pixel, M the samples behind `image`.
/// Where p is 0 or 1 the estimate has no variance: z is 0 when I equals p and
/// +-infinity otherwise (a sample where none can be). Throws ArgumentError for
/// mismatched sizes or M = 0.
std::vector<double> zScores(std::span<const float> image, std::span<const double> reference,
                            uint64_t samples);

/// Share of z-scores with |z| <= limit (infinite ones fail); 1 for an empty list.
double fractionWithin(std::span<const double> z, double limit);

/// The RMS error Monte Carlo predicts for M samples: sqrt(mean p (1 - p) / M)
/// * L W H B. Throws ArgumentError for a wrong size or M = 0.
double predictedRmsGray(std::span<const double> reference, ImageSize size, uint64_t samples,
                        double brightness = kDefaultBrightness, int levels = kDefaultLevels);

}  // namespace mcvr
