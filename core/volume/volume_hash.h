#pragma once
// A fast content hash of a volume's samples, which the server uses to key
// its cloud cache: two volumes with the same hash are taken to be the same.
// Not cryptographic; 128 bits make accidental collisions negligible.

#include <cstdint>
#include <span>
#include <string>

#include "core/volume/slab_source.h"

namespace mcvr {

/// Incremental 128-bit hash of float samples. The samples' bit patterns,
/// two floats to a word, are dealt in turn to kLanes lanes, each with two
/// independent 64-bit multiply-xorshift chains, so that the chains, whose
/// every step waits on the one before, run side by side; the lanes are
/// folded together and finished with the sample count. The digest depends
/// only on the sequence of samples, not on how it was split into update()
/// calls.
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
    static constexpr int kLanes = 4;

    struct Lane {
        uint64_t a, b;
        void mix(uint64_t word) {
            a = (a ^ word) * 0x9E3779B97F4A7C15ull;
            a ^= a >> 32;
            b = (b + word) * 0xC2B2AE3D27D4EB4Full;
            b ^= b >> 29;
        }
    };

    void mix(uint64_t word) { lanes_[words_++ % kLanes].mix(word); }

    // Digits of pi: arbitrary, distinct seeds.
    Lane lanes_[kLanes] = {{0x243F6A8885A308D3ull, 0x13198A2E03707344ull},
                           {0xA4093822299F31D0ull, 0x082EFA98EC4E6C89ull},
                           {0x452821E638D01377ull, 0xBE5466CF34E90C6Cull},
                           {0xC0AC29B7C97C50DDull, 0x3F84D5B5B5470917ull}};
    uint64_t samples_ = 0;
    uint64_t words_ = 0;    ///< words mixed in so far: the next goes to lane words_ % kLanes
    uint32_t pending_ = 0;  ///< an odd sample waiting for its partner
    bool hasPending_ = false;
};

/// Hash of all values of `source` (before its density mapping, if it has
/// one) with its dimensions and spacing mixed in (rewinds before and after).
std::string hashVolume(SlabSource& source);

}  // namespace mcvr
