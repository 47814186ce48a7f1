#pragma once
// Weighted splats of large images, band by band. A worker's partial image
// of float sums is 16 bytes a pixel (64 MiB at 2048^2 in three channels),
// and splatting shuffled samples into one that does not fit the caches
// waits on memory at nearly every sample. So each sample that lands in the
// image is first put in the bucket of its band (2^k consecutive pixels) in
// sample order, and then each band is splatted on its own into a partial
// image of the band that stays in the second-level cache, one worker's
// bucket after the other, and added into the double totals. Every pixel
// receives the same weights in the same order and the same float runs as
// in a whole-image partial image, so the sums are the same, bit for bit.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace mcvr {

/// A sample inside the image, packed in 64 bits: its pixel's offset in its
/// band (the low 15 bits), its normal code (the next 16, unused for
/// depth-cued images) and the bits of its depth-cue factor (the high 32).
using BandSplat = uint64_t;

/// Bands hold at most 2^kMaxBandShift pixels.
inline constexpr int kMaxBandShift = 15;

/// One worker's samples sorted into bands, in sample order within each.
class BandBuckets {
  public:
    /// Empty buckets for `bands` bands of 2^shift pixels; storage is kept.
    void reset(int bands, int shift);

    /// Appends a sample to the bucket of its pixel's band.
    void add(uint32_t pixel, uint16_t code, float depth) {
        Bucket& b = buckets_[pixel >> shift_];
        if (b.used == b.splats.size()) [[unlikely]]
            b.splats.resize(std::max<size_t>(4096, 2 * b.splats.size()));
        uint32_t bits;
        std::memcpy(&bits, &depth, 4);
        b.splats[b.used++] = uint64_t(bits) << 32 | uint64_t(code) << 16 | (pixel & mask_);
    }

    std::span<const BandSplat> band(int b) const {
        return {buckets_[size_t(b)].splats.data(), buckets_[size_t(b)].used};
    }

  private:
    struct Bucket {
        std::vector<BandSplat> splats;
        size_t used = 0;
    };
    std::vector<Bucket> buckets_;
    int shift_ = 0;
    uint32_t mask_ = 0;
};

/// The image totals the bands are added into, as WeightedAccumulator holds
/// them: W*H counts, W*H*channels sums, and per band the sums of squares.
struct BandTotals {
    std::span<uint64_t> counts;
    std::span<double> sums;
    int channels;
    std::vector<std::array<double, 3>> squares;
};

/// The buckets of every worker and the threads' band images, kept from one
/// call to the next.
class BandSplatter {
  public:
    /// Empty buckets for `workers` workers and an image of `pixels` pixels,
    /// in bands of about 32K pixels (half a megabyte of three-channel sums).
    void reset(int workers, int64_t pixels);
    BandBuckets& worker(int w) { return buckets_[size_t(w)]; }

    /// Splats every band (the workers' buckets in worker order) and adds it
    /// into `totals`, bands in parallel. `table` is the shading table (4
    /// floats a code) for three channels, unused for one.
    void splat(const float* table, BandTotals& totals);

    /// A thread's partial images of one band, one per worker.
    struct Scratch {
        std::vector<float> cells;
        std::vector<std::vector<double>> spill;
        std::vector<char> spilled;
    };

  private:
    int shift_ = 0;
    int bands_ = 0;
    int workers_ = 0;
    std::vector<BandBuckets> buckets_;
    std::vector<Scratch> scratch_;
};

}  // namespace mcvr
