#pragma once
// Counter-based random numbers: the n-th number of stream s for sample k is a
// pure function of (seed, k, s). Samplers visit samples slab by slab, in no
// fixed order and on several threads, yet every cloud is reproducible bit
// for bit from its seed, and a sample's numbers can be recomputed instead of
// stored. The generator is SplitMix64 (Steele, Lea, Flood 2014), whose output
// for consecutive counters passes BigCrush; the counter interleaves a few
// streams per sample.

#include <cstdint>

namespace mcvr {

class CounterRng {
  public:
    /// Streams per sample: one for the voxel choice, the rest for offsets.
    static constexpr uint64_t kStreams = 8;

    /// SplitMix64's constants: the counter's step and the two multipliers of
    /// mix(), for vector code that hashes several counters at once.
    static constexpr uint64_t kGolden = 0x9e3779b97f4a7c15ull;
    static constexpr uint64_t kMix1 = 0xbf58476d1ce4e5b9ull, kMix2 = 0x94d049bb133111ebull;

    explicit CounterRng(uint64_t seed) : key_(mix(seed ^ 0x6a09e667f3bcc909ull)) {}

    /// What bits(k, s) hashes: counters of consecutive k are kStreams *
    /// kGolden apart.
    uint64_t counter(uint64_t k, uint64_t s) const {
        return key_ + (k * kStreams + s + 1) * kGolden;
    }

    /// 64 random bits for stream s of sample k.
    uint64_t bits(uint64_t k, uint64_t s) const { return mix(counter(k, s)); }

    /// Uniform double in [0, 1) with 53 random bits.
    double uniform(uint64_t k, uint64_t s) const { return toUnit53(bits(k, s)); }

    static double toUnit53(uint64_t b) { return double(b >> 11) * 0x1.0p-53; }

    /// Splits 64 bits into three uniforms in (0, 1) of 21 bits each, at the
    /// centres of their 2^-21 cells so that their mean is exactly 1/2: enough
    /// for sub-voxel offsets, which are stored with at most 16 bits.
    static void toUnit21x3(uint64_t b, double* u) {
        constexpr double scale = 0x1.0p-21;
        u[0] = (double(b & 0x1fffff) + 0.5) * scale;
        u[1] = (double((b >> 21) & 0x1fffff) + 0.5) * scale;
        u[2] = (double((b >> 42) & 0x1fffff) + 0.5) * scale;
    }

    static uint64_t mix(uint64_t z) {
        z = (z ^ (z >> 30)) * kMix1;
        z = (z ^ (z >> 27)) * kMix2;
        return z ^ (z >> 31);
    }

  private:
    uint64_t key_;
};

}  // namespace mcvr
