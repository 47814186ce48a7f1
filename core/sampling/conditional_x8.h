#pragma once
// The AVX-512 form of the quasi-Monte Carlo sampler's two sweeps
// (conditional_sampler.cpp, PieceBatch): y given z, and x given y and z,
// for up to kSweepX8Lanes samples at a time. Each inversion is a search of
// a kernel-weighted mixture of padded prefix rows, started from the rows'
// quantile guides, and a solve inside the piece found; eight of them run
// in each vector, and the vectors' stages interleave so that their loads
// overlap. They give the bits of the scalar sweeps, which other processors
// run.

#include <algorithm>
#include <cstdint>

#include "core/sampling/kernel.h"
#include "core/sampling/kernel_inversion.h"

namespace mcvr {

/// Whether the sweeps below run on this processor (hasAvx512Dq()).
bool hasConditionalX8();

/// Samples a sweep takes at a time.
inline constexpr int kSweepX8Lanes = 32;

/// The pieces [first, first + count) that a search starts from.
struct PieceRange {
    int32_t first = 0, count = 0;
};

/// The range that the quantile guides g[0 .. n) allow for each of `cells`
/// fraction cells: from the least to the greatest piece of the series with
/// mass (see quantileGuide), or all pieces when none has mass.
template <KernelType K>
inline void mergeGuides(const int32_t* const* g, int n, int cells, int64_t end, PieceRange* out) {
    using Pieces = KernelPieces<K>;
    for (int c = 0; c < cells; ++c) {
        int64_t lo = end, hi = Pieces::kFirst - 1;
        for (int i = 0; i < n; ++i) {
            lo = std::min<int64_t>(lo, g[i][c]);
            hi = std::max<int64_t>(hi, g[i][c + 1]);
        }
        if (lo > hi) lo = Pieces::kFirst, hi = end - 1;
        out[c] = {int32_t(lo), int32_t(hi - lo + 1)};
    }
}

/// The T rows that every series of one sweep mixes, as PieceBatch holds
/// them (padded prefixes offset so that rows[a][0] = P(0); a row of zeros
/// for one that does not exist), and for each of `cells` cells of the
/// fraction u (cell c: u in [c / cells, (c + 1) / cells)) the range of
/// pieces that the quantile guides of those with mass allow.
template <int T>
struct SweepRows {
    const double* rows[T] = {};
    double ends[T][4] = {};  ///< rows[a][end - kBack + e]: the prefixes of their totals
    const PieceRange* ranges = nullptr;
    int cells = 0;
    int64_t end = 0;  ///< the series' last piece + 1: G(end) is the total
};

/// The marginal of z and how sorted indices map to its fractions: sample j
/// inverts it at j * uScale, and its Halton index is the m-bit reversal of j.
struct ZMarginal {
    const double* prefix = nullptr;  ///< padded prefix of the slice sums
    double total = 0.0, uScale = 0.0;
    int m = 0;  ///< at most 32
};

/// y given z for the samples j = first .. first + n - 1 (n <= kSweepX8Lanes),
/// whose z lies in piece `piece`, against the row sums of its slices: each
/// one's offset zTau across the z piece, its y piece and its offset yTau.
/// Returns a mask of the lanes that the scalar path must place instead
/// (no mass at their z, or a piece outside the guides' bounds), whose
/// outputs are left unset.
template <KernelType K>
uint32_t sweepYX8(const ZMarginal& z, int64_t piece, const SweepRows<kTapCount<K>>& rows,
                  int64_t first, int n, double* zTau, int32_t* yPiece, double* yTau);

/// A sample's offsets across its z piece and its y piece.
struct PieceOffsets {
    double z, y;
};
static_assert(sizeof(PieceOffsets) == 2 * sizeof(double), "the x sweeps load them as doubles");

/// The samples of one x sweep, all in z piece zPiece and y piece yPiece:
/// sample l has sorted index jb + offset[l], and offsets tau[l] across
/// those pieces.
struct XSweepSamples {
    const uint16_t* offset = nullptr;
    const PieceOffsets* tau = nullptr;
    int64_t jb = 0, zPiece = 0, yPiece = 0;
};

/// A cloud's positions as samplers write them: sample j (sorted index) at
/// j - 1, in UNorm16 quantized as PointCloud::set does, or in Float32.
struct PositionStore {
    uint16_t* unorm16 = nullptr;  ///< or null, and then
    float* float32 = nullptr;
    double lo[3] = {}, inverseExtent[3] = {};
};

/// x given y and z for n <= kSweepX8Lanes samples, whose rows their z and y
/// pieces mix: each one's position, written to `store`. Returns the lanes for
/// the scalar path, as sweepYX8 does; nothing is written for them.
template <KernelType K>
uint32_t sweepXX8(const SweepRows<kTapCount<K> * kTapCount<K>>& rows, int m,
                  const XSweepSamples& samples, int n, const PositionStore& store);

}  // namespace mcvr
