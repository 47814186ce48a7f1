#include "core/render/band_splats.h"

#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <cstring>

#include "core/render/weighted_cells.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

/// A bucket's samples for scatterSamples, with the weights of the
/// whole-image path: (s d, s d, s d, 1) or (d, 1).
template <int Stride>
struct SplatSamples {
    const BandSplat* splats;
    const float* table;

    uint32_t pixel(int k) const { return uint32_t(splats[k]) & ((1u << kMaxBandShift) - 1); }
    __m128 weight(int k) const {
        const uint32_t bits = uint32_t(splats[k] >> 32);
        float d;
        std::memcpy(&d, &bits, 4);
        if constexpr (Stride == 4) {
            const size_t code = (splats[k] >> 16) & 0xFFFF;
            const __m128 w = _mm_mul_ps(_mm_loadu_ps(table + 4 * code), _mm_set1_ps(d));
            const __m128 sums = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
            return _mm_or_ps(_mm_and_ps(w, sums), _mm_setr_ps(0.0f, 0.0f, 0.0f, 1.0f));
        } else {
            return _mm_setr_ps(d, 1.0f, 0.0f, 0.0f);
        }
    }
};

using Scratch = BandSplatter::Scratch;

/// Adds each worker's partial band into the totals as a whole-image merge
/// does, worker by worker, and zeroes it.
void flushBand(Scratch& s, std::span<const BandBuckets> workers, int b, int64_t start, int64_t n,
               int64_t bandPixels, int stride, BandTotals& totals) {
    const size_t channels = size_t(totals.channels), st = size_t(stride);
    for (size_t w = 0; w < workers.size(); ++w) {
        if (workers[w].band(b).empty()) continue;
        float* cells = s.cells.data() + size_t(w) * size_t(bandPixels) * st;
        const double* spill = s.spill[w].data();
        const bool spilled = s.spilled[w];
        for (size_t i = 0; i < size_t(n); ++i) {
            float* cell = cells + st * i;
            uint64_t count = uint64_t(cell[st - 1]);
            if (spilled) count += uint64_t(spill[st * i + st - 1]);
            totals.counts[size_t(start) + i] += count;
            for (size_t c = 0; c < channels; ++c) {
                double sum = cell[c];
                if (spilled) sum += spill[st * i + c];
                totals.sums[(size_t(start) + i) * channels + c] += sum;
            }
            std::fill(cell, cell + st, 0.0f);
        }
        if (spilled) std::fill(s.spill[w].begin(), s.spill[w].end(), 0.0);
        s.spilled[w] = false;
    }
}

template <int Stride>
void splatBand(Scratch& s, std::span<const BandBuckets> workers, int b, int shift,
               const float* table, BandTotals& totals) {
    const int64_t bandPixels = int64_t(1) << shift, start = int64_t(b) << shift;
    const int64_t n = std::min<int64_t>(bandPixels, int64_t(totals.counts.size()) - start);
    s.cells.resize(workers.size() * size_t(bandPixels) * Stride, 0.0f);
    s.spill.resize(workers.size());
    s.spilled.resize(workers.size(), false);
    for (size_t w = 0; w < workers.size(); ++w) {
        const std::span<const BandSplat> bucket = workers[w].band(b);
        bool spilled = false;
        CellImage out{s.cells.data() + w * size_t(bandPixels) * Stride,
                      Stride,
                      &s.spill[w],
                      &spilled,
                      bandPixels,
                      {}};
        // Pieces below 2^30: scatterSamples counts in int.
        for (size_t first = 0; first < bucket.size(); first += size_t(1) << 30) {
            const int m = int(std::min(bucket.size() - first, size_t(1) << 30));
            scatterSamples<Stride>(SplatSamples<Stride>{bucket.data() + first, table}, m, out);
        }
        s.spilled[w] = spilled;
        for (int c = 0; c < 3; ++c) totals.squares[size_t(b)][size_t(c)] += out.squares[c];
    }
    flushBand(s, workers, b, start, n, bandPixels, Stride, totals);
}

}  // namespace

void BandBuckets::reset(int bands, int shift) {
    shift_ = shift;
    mask_ = (1u << shift) - 1;
    buckets_.resize(size_t(bands));
    for (auto& b : buckets_) b.used = 0;
}

void BandSplatter::reset(int workers, int64_t pixels) {
    shift_ = std::min(kMaxBandShift, int(std::bit_width(uint64_t(std::max<int64_t>(pixels, 1)))));
    bands_ = int((pixels + (int64_t(1) << shift_) - 1) >> shift_);
    workers_ = workers;
    if (buckets_.size() < size_t(workers)) buckets_.resize(size_t(workers));
    for (int w = 0; w < workers; ++w) buckets_[size_t(w)].reset(bands_, shift_);
}

void BandSplatter::splat(const float* table, BandTotals& totals) {
    totals.squares.assign(size_t(bands_), {});
    scratch_.resize(size_t(workerCount()));
    const std::span<const BandBuckets> workers(buckets_.data(), size_t(workers_));
    // Bands hold more samples near the image centre: a balanced split. Each
    // band is added by one thread alone, so the split changes no sum.
    parallelForBalanced(0, bands_, 1, [&](int thread, int64_t begin, int64_t end) {
        Scratch& s = scratch_[size_t(thread)];
        for (int64_t b = begin; b < end; ++b) {
            if (totals.channels == 3)
                splatBand<4>(s, workers, int(b), shift_, table, totals);
            else
                splatBand<2>(s, workers, int(b), shift_, table, totals);
        }
    });
}

}  // namespace mcvr
