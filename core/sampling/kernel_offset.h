#pragma once
// Random sub-voxel offsets t_k drawn from the reconstruction kernel (Eq. 14:
// x_k = v_i + t_k), one independent offset per axis, from the sample's own
// counter-based streams 1.. so that they never correlate with the voxel
// choice (stream 0).

#include <glm/vec3.hpp>

#include "core/sampling/counter_rng.h"
#include "core/sampling/kernel.h"

namespace mcvr {

template <KernelType K>
inline glm::dvec3 drawKernelOffset(const CounterRng& rng, uint64_t k) {
    constexpr int order = K == KernelType::Box ? 1 : (K == KernelType::Tent ? 2 : 4);
    double u[3 * order];
    for (int h = 0; h < order; ++h) CounterRng::toUnit21x3(rng.bits(k, 1 + h), u + 3 * h);
    glm::dvec3 t;
    for (int a = 0; a < 3; ++a) {
        double sum = 0.0;
        for (int h = 0; h < order; ++h) sum += u[a + 3 * h];
        t[a] = sum - 0.5 * order;
    }
    return t;
}

}  // namespace mcvr
