#pragma once
// The bias test of an estimated image against the exact one: the image is
// cut into square blocks, and in each the summed difference is divided by
// the root of the summed estimated variances. An unbiased estimate with a
// sound error estimate gives z-scores of a standard normal per block.

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "core/render/view.h"

namespace mcvr::test {

/// A block's z-score and where it starts.
struct BlockZ {
    int x = 0, y = 0;
    double z = 0.0;
};

/// The z-score of every block of `side` x `side` pixels whose estimated
/// variance is not zero (the last row and column of blocks may be smaller).
inline std::vector<BlockZ> blockZScores(std::span<const float> image, std::span<const double> exact,
                                        std::span<const double> standardErrors, ImageSize size,
                                        int side = 16) {
    std::vector<BlockZ> out;
    for (int by = 0; by < size.height; by += side)
        for (int bx = 0; bx < size.width; bx += side) {
            double bias = 0.0, var = 0.0;
            for (int y = by; y < std::min(by + side, size.height); ++y)
                for (int x = bx; x < std::min(bx + side, size.width); ++x) {
                    const size_t i = size_t(y) * size_t(size.width) + size_t(x);
                    bias += image[i] - exact[i];
                    var += standardErrors[i] * standardErrors[i];
                }
            if (var > 0.0) out.push_back({bx, by, bias / std::sqrt(var)});
        }
    return out;
}

}  // namespace mcvr::test
