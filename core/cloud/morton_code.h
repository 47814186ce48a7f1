#pragma once
// Three-dimensional Morton (Z-order) codes: the bits of x, y and z
// interleaved as ... z1 y1 x1 z0 y0 x0. Sorting cells by their code keeps
// cells that are close in space close in the order, so the gaps between
// consecutive codes of a sorted set are small where the set is dense.

#include <array>
#include <cstdint>

namespace mcvr {

/// Bits per axis a 64-bit code holds.
inline constexpr int kMortonAxisBits = 21;

/// x's low 21 bits moved to bit positions 0, 3, 6, ...
constexpr uint64_t mortonSpread(uint64_t x) {
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
}

constexpr uint64_t mortonEncode(uint32_t x, uint32_t y, uint32_t z) {
    return mortonSpread(x) | mortonSpread(y) << 1 | mortonSpread(z) << 2;
}

/// Decodes codes nine bits (three per axis) at a time through a 4 KiB table,
/// which costs a third of the shifts and masks of the bit tricks.
class MortonDecoder {
  public:
    /// For codes of at most 3 * axisBits bits.
    explicit constexpr MortonDecoder(int axisBits) : steps_((axisBits + 2) / 3) {
        for (uint32_t v = 0; v < 512; ++v) {
            uint64_t x = 0, y = 0, z = 0;
            for (int b = 0; b < 3; ++b) {
                x |= uint64_t((v >> (3 * b)) & 1) << b;
                y |= uint64_t((v >> (3 * b + 1)) & 1) << b;
                z |= uint64_t((v >> (3 * b + 2)) & 1) << b;
            }
            table_[v] = x | y << kMortonAxisBits | z << (2 * kMortonAxisBits);
        }
    }

    /// (x, y, z) of `code`.
    std::array<uint32_t, 3> operator()(uint64_t code) const {
        uint64_t packed = 0;
        for (int s = 0; s < steps_; ++s) packed |= table_[(code >> (9 * s)) & 511] << (3 * s);
        constexpr uint64_t mask = (uint64_t(1) << kMortonAxisBits) - 1;
        return {uint32_t(packed & mask), uint32_t((packed >> kMortonAxisBits) & mask),
                uint32_t(packed >> (2 * kMortonAxisBits))};
    }

  private:
    int steps_;
    std::array<uint64_t, 512> table_{};
};

}  // namespace mcvr
