#include "core/render/view_budget.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/render/accumulator.h"
#include "core/util/error.h"

namespace mcvr {

uint64_t samplesForOneGrayLevelInView(ImageSize size, double fractionInImage, double brightness,
                                      int levels) {
    if (!(fractionInImage > 0.0 && fractionInImage <= 1.0))
        throw ArgumentError("share of samples in the image " + std::to_string(fractionInImage) +
                            ": expected a number in (0, 1]");
    // Checks brightness and levels the same way, and is exact at phi = 1.
    if (fractionInImage == 1.0) return samplesForOneGrayLevel(size, brightness, levels);
    const double bl = brightness * levels;
    const double phi = fractionInImage;
    return static_cast<uint64_t>(std::ceil(phi * (double(size.pixels()) - phi) * bl * bl));
}

uint64_t samplesForZoomedImage(ImageSize size, double zoom, double brightness, int levels) {
    if (!(zoom >= 1.0) || !std::isfinite(zoom))
        throw ArgumentError("zoom " + std::to_string(zoom) + ": expected a finite number >= 1");
    return samplesForOneGrayLevelInView(size, 1.0 / (zoom * zoom), brightness * zoom * zoom,
                                        levels);
}

int positionBitsForView(const VolumeInfo& volume, const Camera& camera) {
    constexpr int kMaxBits = 32;
    double pixel = camera.pixelSize();
    if (camera.perspective()) {
        const double r0 = camera.baseRadius();
        const double nearest = camera.view().distance * r0 - r0;
        if (nearest <= 0.0) return kMaxBits;
        pixel = 2.0 * nearest * camera.tanHalfFov() / camera.size().height;
    }
    const glm::dvec3 e = volume.extent();
    const double cells = std::max({e.x, e.y, e.z}) / (pixel / 4.0);
    return std::clamp(int(std::ceil(std::log2(cells))), 1, kMaxBits);
}

ViewBudget viewBudget(const Accumulator& acc, const VolumeInfo& volume, const Camera& camera,
                      double brightness, int levels) {
    ViewBudget b;
    b.samples = acc.total();
    const auto counts = acc.counts();
    b.samplesInImage = std::accumulate(counts.begin(), counts.end(), uint64_t(0));
    if (b.samples > 0) b.fractionInImage = double(b.samplesInImage) / double(b.samples);
    b.samplesNeeded = b.samplesInImage > 0 ? samplesForOneGrayLevelInView(
                                                 acc.size(), b.fractionInImage, brightness, levels)
                                           : samplesForOneGrayLevel(acc.size(), brightness, levels);
    b.positionBits = positionBitsForView(volume, camera);
    return b;
}

}  // namespace mcvr
