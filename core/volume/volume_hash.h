#pragma once
// A fast content hash of a volume's samples, which the server uses to key
// its cloud cache: two volumes with the same hash are taken to be the same.
// Not cryptographic; 128 bits make accidental collisions negligible.

#include <cstdint>
#include <span>
#include <string>

#include "core/volume/slab_source.h"

namespace mcvr {

/// Incremental 128-bit hash of float samples: two independent 64-bit
/// multiply-xorshift lanes over the samples' bit patterns (two floats per
/// step), finished with the sample count. The digest depends only on the
/// sequence of samples, not on how it was split into update() calls.
class VolumeHasher {
  public:
    /// A hasher with the geometry of `info` (dimensions, spacing) mixed in,
    /// ready for the samples in file order: what hashVolume() uses.
    static VolumeHasher forVolume(const VolumeInfo& info);

    /// Mixes one word (dimensions, spacing) in; call before the samples.
    void updateWord(uint64_t word);
    void update(std::span<const float> samples);
    /// 32 lower-case hex digits; the hasher can still be updated after.
    std::string hex() const;

  private:
    void mix(uint64_t word) {
        a_ = (a_ ^ word) * 0x9E3779B97F4A7C15ull;
        a_ ^= a_ >> 32;
        b_ = (b_ + word) * 0xC2B2AE3D27D4EB4Full;
        b_ ^= b_ >> 29;
    }

    uint64_t a_ = 0x243F6A8885A308D3ull;  // digits of pi: arbitrary, distinct seeds
    uint64_t b_ = 0x13198A2E03707344ull;
    uint64_t samples_ = 0;
    uint32_t pending_ = 0;  ///< an odd sample waiting for its partner
    bool hasPending_ = false;
};

/// Hash of all samples of `source` with its dimensions and spacing mixed
/// in (rewinds before and after).
std::string hashVolume(SlabSource& source);

}  // namespace mcvr
