#include "core/cloud/image_target.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/util/error.h"

namespace mcvr {

double finestPixelVoxels(const VolumeInfo& volume, const ImageTarget& target) {
    if (target.width < 1 || target.height < 1)
        throw ArgumentError("image target " + std::to_string(target.width) + "x" +
                            std::to_string(target.height) + ": each side needs at least one pixel");
    if (!(target.maxZoom >= 1.0) || !std::isfinite(target.maxZoom))
        throw ArgumentError("image target zoom " + std::to_string(target.maxZoom) +
                            ": expected a finite number of at least 1");
    const double pixel = 2.0 * volume.boundingRadius() /
                         (target.maxZoom * double(std::min(target.width, target.height)));
    const glm::dvec3& s = volume.spacing;
    return pixel / std::max({s.x, s.y, s.z});
}

double precisionForImages(const VolumeInfo& volume, const ImageTarget& target) {
    const double quarter = finestPixelVoxels(volume, target) / 4.0;
    return std::ldexp(1.0, std::clamp(int(std::floor(std::log2(quarter))), -16, 16));
}

}  // namespace mcvr
