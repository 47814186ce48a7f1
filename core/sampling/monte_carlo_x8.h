#pragma once
// The AVX-512 forms of the Monte Carlo sampler's two inner loops
// (cumulative_sampler.cpp): the bucket of each r_k for the counting sort,
// and the placement of a run of samples (r_k, the voxel that holds it in
// the slab's CDF, the kernel offset, the 16-bit position). They give the
// bits of the scalar loops, which other processors run.

#include <cstdint>

#include <glm/vec3.hpp>

#include "core/sampling/counter_rng.h"
#include "core/sampling/kernel.h"

namespace mcvr {

/// A slab's voxel CDF as the sampler holds it: the cumulative masses of the
/// slab's non-zero voxels, their indices in the slab, and the guide table
/// of the indexed search over guideSize cells, one entry per 2^guideShift
/// of them (guide[c]: the first entry with cum > lo + 2^guideShift c /
/// guideScale).
struct CdfView {
    const double* cum = nullptr;
    const uint32_t* voxel = nullptr;
    const uint32_t* guide = nullptr;
    uint64_t entries = 0, guideSize = 0;
    double lo = 0.0, guideScale = 0.0;
    int guideShift = 0;
};

/// What turns a voxel index of a slab into a stored position.
struct SlabFrame {
    uint32_t nx = 1, ny = 1;                      ///< voxels per row, rows per slice
    int64_t z0 = 0;                               ///< the slab's first slice
    glm::dvec3 frameLo{0.0}, inverseExtent{1.0};  ///< the cloud's PositionFrame
};

/// Whether the loops below run on this processor (hasAvx512Dq()).
bool hasMonteCarloX8();

/// The sort's buckets: slab s holds the masses [before[s], before[s + 1])
/// and buckets first[s] .. first[s + 1] - 1, scale[s] of them per unit mass.
struct BucketPlan {
    const double* before = nullptr;   ///< slabs + 1 entries
    const double* scale = nullptr;    ///< slabs entries
    const uint64_t* first = nullptr;  ///< slabs + 1 entries
    int slabs = 0;
};

/// Slabs the bucket loop takes: it finds a sample's slab by comparing its
/// mass with every slab boundary.
inline constexpr int kBucketX8Slabs = 16;

/// The buckets of samples first .. first + n - 1 (r_k = rng.uniform(k, 0),
/// the mass total * r_k), for a plan of at most kBucketX8Slabs slabs.
void bucketsX8(const CounterRng& rng, double total, const BucketPlan& plan, uint64_t first, int n,
               uint16_t* bucket);

/// Samples placeX8 takes at a time.
inline constexpr int kVectorRun = 32;

/// For n <= kVectorRun generation indices k: the voxel of cdf whose interval holds
/// rng.uniform(k, 0) * total, moved by the kernel offset of k, quantized to
/// 16 bits per axis over the frame; x, y, z of sample i go to q[3i..3i+2].
template <KernelType K>
void placeX8(const CounterRng& rng, double total, const CdfView& cdf, const SlabFrame& frame,
             const uint32_t* k, int n, uint16_t* q);

}  // namespace mcvr
