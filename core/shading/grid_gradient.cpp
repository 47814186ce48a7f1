#include "core/shading/grid_gradient.h"

#include <cmath>

namespace mcvr {
namespace {

// Calls emit(v, gx, gy, gz) for every voxel v of slice k.
template <typename Emit>
void forEachGradient(const SliceWindow& window, const VolumeInfo& info, int64_t k, Emit&& emit) {
    const int64_t nx = info.dims[0], ny = info.dims[1];
    const float hx = float(0.5 / info.spacing.x), hy = float(0.5 / info.spacing.y),
                hz = float(0.5 / info.spacing.z);
    const float* here = window.slice(k);
    const float* below = window.slice(k - 1);
    const float* above = window.slice(k + 1);
    for (int64_t j = 0; j < ny; ++j) {
        const float* row = here + j * nx;
        const float* rowDown = j > 0 ? row - nx : nullptr;
        const float* rowUp = j + 1 < ny ? row + nx : nullptr;
        for (int64_t i = 0; i < nx; ++i) {
            const int64_t v = j * nx + i;
            const float left = i > 0 ? row[i - 1] : 0.0f;
            const float right = i + 1 < nx ? row[i + 1] : 0.0f;
            const float down = rowDown ? rowDown[i] : 0.0f;
            const float up = rowUp ? rowUp[i] : 0.0f;
            const float back = below ? below[v] : 0.0f;
            const float front = above ? above[v] : 0.0f;
            emit(v, (right - left) * hx, (up - down) * hy, (front - back) * hz);
        }
    }
}

}  // namespace

void gradientSlice(const SliceWindow& window, const VolumeInfo& info, int64_t k, float* out) {
    forEachGradient(window, info, k, [out](int64_t v, float gx, float gy, float gz) {
        out[3 * v] = gx;
        out[3 * v + 1] = gy;
        out[3 * v + 2] = gz;
    });
}

void gradientMagnitudeSlice(const SliceWindow& window, const VolumeInfo& info, int64_t k,
                            float* out) {
    forEachGradient(window, info, k, [out](int64_t v, float gx, float gy, float gz) {
        out[v] = std::sqrt(gx * gx + gy * gy + gz * gz);
    });
}

}  // namespace mcvr
