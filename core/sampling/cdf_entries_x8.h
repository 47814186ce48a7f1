#pragma once
// The entries of a slab's voxel CDF (cumulative_sampler.cpp) made sixteen
// samples at a time, on processors with AVX-512 (hasMonteCarloX8()). The
// scalar table sums one sample after another, each addition waiting for the
// last; where every sample is a whole number and every sum stays below
// 2^53, each sum is exact, so any order of the additions gives its bits,
// and these loops add within a vector at once.

#include <cstdint>

namespace mcvr {

/// What cdfEntriesX8 needs to know of a slice first.
struct SliceFill {
    uint64_t positive = 0;  ///< samples > 0: the slice's CDF entries
    bool whole = true;      ///< every sample is a whole number
};

/// Counts the positive samples of p[0, n) and tells whether all are whole.
SliceFill sliceFillX8(const float* p, int64_t n);

/// Whether the sums of slices whose samples are all whole numbers
/// (`whole`), from a cumulative mass `base` to one of `end` at most, are
/// exact: `base` is a whole number and `end` below 2^52 (a margin for the
/// rounding of the first pass's sums, from which `end` comes).
bool cdfSumsExact(bool whole, double base, double end);

/// For each positive p[v], v = 0 .. n - 1 in order: cum[e] = start plus the
/// sum of the positive samples up to and including p[v], voxel[e] = first +
/// v, e counting from 0. Gives the bits of the sequential sums where
/// cdfSumsExact holds for the slice. Returns the entries written.
uint64_t cdfEntriesX8(const float* p, int64_t n, double start, uint32_t first, double* cum,
                      uint32_t* voxel);

}  // namespace mcvr
