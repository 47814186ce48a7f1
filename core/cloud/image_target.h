#pragma once
// What a cloud is for: the largest image and the deepest zoom it must serve.
// Preprocessing derives from it how finely positions are worth storing; a
// cloud holds no more than its images can show.

#include "core/volume/volume_info.h"

namespace mcvr {

struct ImageTarget {
    int width = 512;  ///< the largest image, in pixels
    int height = 512;
    double maxZoom = 1.0;  ///< the deepest zoom (CONVENTIONS.md), at least 1
    bool operator==(const ImageTarget&) const = default;
};

/// Edge of the finest pixel the target renders, in voxels along the axis
/// of the volume's largest spacing: 2 R / (maxZoom min(W, H)) / max(spacing),
/// R the volume's bounding radius. Cells are cubes in voxels, so that axis
/// has the widest cells in world units. Throws ArgumentError for sides
/// below 1 or a zoom that is not a finite number >= 1.
double finestPixelVoxels(const VolumeInfo& volume, const ImageTarget& target);

/// The position precision for the target: a quarter of its finest pixel,
/// rounded down to a power of two (from 2^-16 to 2^16 voxels), so that no
/// cell is wider than a quarter pixel along any axis and the cells add an
/// error below a tenth of the Monte Carlo error at the Eq. 17 sample count
/// (tests/core/cloud/test_set_accuracy.cpp).
double precisionForImages(const VolumeInfo& volume, const ImageTarget& target);

}  // namespace mcvr
