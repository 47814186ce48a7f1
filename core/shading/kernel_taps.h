#pragma once
// The grid points a reconstruction kernel reaches from a point, along one
// axis, and their weights h(u - i): what interpolating grid values (here
// central-difference gradients) at a sample costs, in closed form for each
// kernel instead of one kernelPdf() call per tap.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/sampling/kernel.h"

namespace mcvr {

/// Taps first .. first + count - 1, weights w[0 .. count), all inside
/// [0, n); taps outside the volume (zero density there) are left out.
struct AxisTaps {
    int64_t first = 0;
    int count = 0;
    double w[4] = {0.0, 0.0, 0.0, 0.0};
};

/// The taps of `kernel` at voxel-index coordinate u on an axis of n samples.
inline AxisTaps axisTaps(KernelType kernel, double u, int64_t n) {
    double w[4];
    int64_t i0 = 0;
    int order = 1;
    switch (kernel) {
        case KernelType::Box:
            i0 = static_cast<int64_t>(std::floor(u + 0.5));
            w[0] = 1.0;
            break;
        case KernelType::Tent: {
            i0 = static_cast<int64_t>(std::floor(u));
            const double f = u - double(i0);
            w[0] = 1.0 - f;
            w[1] = f;
            order = 2;
            break;
        }
        case KernelType::BSpline: {
            // The uniform cubic B-spline's four weights at fraction f past tap i0 + 1.
            const int64_t base = static_cast<int64_t>(std::floor(u));
            const double f = u - double(base), g = 1.0 - f;
            i0 = base - 1;
            w[0] = g * g * g / 6.0;
            w[1] = (3.0 * f * f * f - 6.0 * f * f + 4.0) / 6.0;
            w[2] = (-3.0 * f * f * f + 3.0 * f * f + 3.0 * f + 1.0) / 6.0;
            w[3] = f * f * f / 6.0;
            order = 4;
            break;
        }
    }
    AxisTaps taps;
    const int64_t lo = std::max<int64_t>(i0, 0), hi = std::min<int64_t>(i0 + order, n);
    taps.first = lo;
    for (int64_t i = lo; i < hi; ++i) taps.w[taps.count++] = w[i - i0];
    return taps;
}

}  // namespace mcvr
