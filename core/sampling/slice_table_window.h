#pragma once
// What the quasi-Monte Carlo sampler (conditional_sampler.cpp) reads of the
// volume: for each z-slice, padded prefix sums of its rows and of its row
// sums, with quantile guides that start each inversion near its answer;
// and the window of such tables that the z-pieces being sampled need, read
// front to back in one pass. Internal to core/sampling.

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "core/sampling/kernel_inversion.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/uninitialized.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// Cells of the quantile guides of a slice's rows and of its row sums. More
/// cells start a search closer to its answer, and cost 4 bytes a cell a row
/// and the time to build them.
inline constexpr int kRowGuideCells = 64;
inline constexpr int kSumGuideCells = 256;

/// Slices that the pieces of z read: piece p mixes slices p + kTapLo .. p + kTapHi.
template <KernelType K>
inline constexpr int64_t kTapLo = K == KernelType::BSpline ? -1 : 0;
template <KernelType K>
inline constexpr int64_t kTapHi = K == KernelType::Box ? 0 : (K == KernelType::Tent ? 1 : 2);

/// Where a slice table keeps its rows' prefixes (ny rows of nx + 2 pad)
/// and their quantile guides (ny of kRowGuideCells + 1), the bulk of it.
struct TableSlot {
    double* rows = nullptr;
    int32_t* rowGuides = nullptr;

    static int64_t rowDoubles(int64_t nx, int64_t ny) { return ny * (nx + 2 * kPrefixPad); }
    static int64_t guideEntries(int64_t ny) { return ny * (kRowGuideCells + 1); }
};

/// Everything the y and x conditionals read from one slice.
template <KernelType K>
class SliceTable {
  public:
    void build(int64_t slice, const float* f, int64_t nx, int64_t ny, TableSlot slot) {
        z_ = slice;
        nx_ = nx;
        rows_ = slot.rows;
        rowGuides_ = slot.rowGuides;
        const int64_t stride = nx + 2 * kPrefixPad;
        // Every entry is written below: the pads before each prefix with
        // zeros, the rest with the prefix, so nothing is zeroed first.
        sums_.assign(size_t(ny + 2 * kPrefixPad), 0.0);
        double sumRun = 0.0;
        for (int64_t j = 0; j < ny; ++j) {
            double* p = rows_ + j * stride + kPrefixPad;
            std::fill(p - kPrefixPad, p, 0.0);
            double run = 0.0;
            for (int64_t i = 0; i < nx; ++i) p[i] = run += f[j * nx + i];
            for (int64_t i = nx; i < nx + kPrefixPad; ++i) p[i] = run;
            sums_[size_t(kPrefixPad + j)] = sumRun += run;
        }
        for (int64_t j = ny; j < ny + kPrefixPad; ++j) sums_[size_t(kPrefixPad + j)] = sumRun;
        buildGuides(ny);
    }

    int64_t z() const { return z_; }
    /// Padded prefix of row j (offset so that p[0] = P(0)).
    const double* row(int64_t j) const { return rows_ + j * (nx_ + 2 * kPrefixPad) + kPrefixPad; }
    /// Padded prefix of the row sums.
    const double* rowSums() const { return sums_.data() + kPrefixPad; }
    /// Quantile guide of row j (kRowGuideCells + 1 pieces), null without mass.
    const int32_t* rowGuide(int64_t j) const { return guide(rowGuides_, j, kRowGuideCells); }
    /// Quantile guide of the row sums (kSumGuideCells + 1 pieces), null without mass.
    const int32_t* sumGuide() const { return guide(sumGuide_.data(), 0, kSumGuideCells); }

  private:
    static constexpr int32_t kNoMass = std::numeric_limits<int32_t>::min();

    void buildGuides(int64_t ny) {
        for (int64_t j = 0; j < ny; ++j) {
            int32_t* g = rowGuides_ + j * (kRowGuideCells + 1);
            if (!quantileGuide<K>(PrefixSeries{row(j)}, nx_, kRowGuideCells, g)) g[0] = kNoMass;
        }
        sumGuide_.resize(kSumGuideCells + 1);
        if (!quantileGuide<K>(PrefixSeries{rowSums()}, ny, kSumGuideCells, sumGuide_.data()))
            sumGuide_[0] = kNoMass;
    }

    static const int32_t* guide(const int32_t* g, int64_t j, int cells) {
        const int32_t* p = g + j * (cells + 1);
        return p[0] == kNoMass ? nullptr : p;
    }

    int64_t z_ = 0, nx_ = 0;
    double* rows_ = nullptr;        // in the window's slot: ny rows of (nx + 2 pad) prefixes
    int32_t* rowGuides_ = nullptr;  // in the slot too
    std::vector<double> sums_;      // ny + 2 pad padded prefix of row sums
    std::vector<int32_t> sumGuide_;
};

/// The slice tables that the pieces being sampled need, read in order. The
/// window holds at most `held` tables at a time, whose bulk lives in as many
/// slots of one mapping (in huge pages when it is large), reused as the window moves on: fresh
/// memory for every table would cost a page fault every 4 KiB, which is dear
/// on virtual machines (core/util/huge_pages.h).
template <KernelType K>
class SliceTableWindow {
  public:
    SliceTableWindow(SlabSource& source, int64_t held)
        : source_(source),
          info_(source.info()),
          held_(std::clamp<int64_t>(held, 1, info_.dims[2])),
          rowStore_(size_t(held_ * TableSlot::rowDoubles(info_.dims[0], info_.dims[1]))),
          guideStore_(size_t(held_ * TableSlot::guideEntries(info_.dims[1]))) {}

    /// Makes slices [lo, hi] (clamped to the volume) available: at most
    /// `held` of them. Slices are read a few at a time (all at once from a
    /// source that holds them) and their tables built side by side.
    void require(int64_t lo, int64_t hi) {
        while (!tables_.empty() && tables_.front().z() < lo) tables_.pop_front();
        hi = std::min(hi, info_.dims[2] - 1);
        assert(hi - std::max(lo, int64_t(0)) < held_);
        while (next_ <= hi) {
            int64_t count = hi - next_ + 1;
            std::span<const float> slices = source_.readInPlace(count);
            if (slices.empty()) {
                count = std::min(count, kReadAhead);
                slices = readSlices(source_, count, buffer_);
            }
            if (int64_t(slices.size()) != count * info_.sliceVoxels())
                throw VolumeError(info_.path + ": the data ended before slice " +
                                  std::to_string(next_ + count) + " on the second pass");
            // Slices read on the way to `lo` (a read of a few, past pieces
            // without samples) are passed over; only those from `lo` on are built.
            const int64_t first = std::max(lo, next_), end = next_ + count;
            if (first < end) {
                const size_t built = tables_.size();
                tables_.resize(built + size_t(end - first));
                // Balanced: slices without mass build faster, so a static split
                // would leave one worker waiting for the other.
                parallelForBalanced(first, end, 1, [&](int, int64_t b, int64_t e) {
                    for (int64_t z = b; z < e; ++z)
                        tables_[built + size_t(z - first)].build(
                            z, slices.data() + (z - next_) * info_.sliceVoxels(), info_.dims[0],
                            info_.dims[1], slot(z));
                });
            }
            next_ = end;
        }
    }

    /// The table of slice z, or null when it is outside the volume.
    const SliceTable<K>* find(int64_t z) const {
        if (tables_.empty() || z < tables_.front().z() || z > tables_.back().z()) return nullptr;
        return &tables_[size_t(z - tables_.front().z())];
    }

  private:
    static constexpr int64_t kReadAhead = 8;

    // Slices held at once are consecutive and at most held_, so their slots differ.
    TableSlot slot(int64_t z) {
        const int64_t s = z % held_;
        return {rowStore_.data() + s * TableSlot::rowDoubles(info_.dims[0], info_.dims[1]),
                guideStore_.data() + s * TableSlot::guideEntries(info_.dims[1])};
    }

    SlabSource& source_;
    const VolumeInfo& info_;
    int64_t held_;
    UninitializedVector<double> rowStore_;
    UninitializedVector<int32_t> guideStore_;
    UninitializedVector<float> buffer_;  // slices read, unless the source holds them
    std::deque<SliceTable<K>> tables_;
    int64_t next_ = 0;
};

}  // namespace mcvr
