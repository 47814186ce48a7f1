#include "core/sampling/bit_reversal.h"

#include <array>
#include <bit>
#include <cassert>
#include <cstring>
#include <vector>

#include "core/sampling/radical_inverse.h"
#include "core/util/parallel.h"

namespace mcvr {
namespace {

// An index j of m bits splits as (a, b, c): q high bits, m - 2q middle bits,
// q low bits. Its reverse is (rev c, rev b, rev a), so the 2^q x 2^q samples
// with middle bits b (tile b: rows a, each a run of 2^q consecutive samples)
// land in tile rev b, transposed and with rows and columns reversed. Tiles b
// and rev b swap; with 2^q = 32 a row is 192 or 384 bytes and a pair of
// tiles fits in the L1 cache.
constexpr int kTileBits = 5;
constexpr size_t kTileSide = size_t(1) << kTileBits;
// Bytes past a loaded tile that an 8-byte move of its last element may read.
constexpr size_t kTileSlack = 8;

template <size_t E>
class TiledReversal {
  public:
    TiledReversal(std::byte* data, int m) : data_(data), m_(m) {
        for (size_t i = 0; i < kTileSide; ++i) rev_[i] = uint8_t(reverseBits(i, kTileBits));
    }

    int middleBits() const { return m_ - 2 * kTileBits; }

    // Swaps tile b with tile rev b (or reverses tile b in place when b = rev b).
    void swapPair(uint64_t b, std::byte* scratchA, std::byte* scratchB) const {
        const uint64_t rb = reverseBits(b, middleBits());
        if (rb < b) return;  // the pair belongs to rb
        load(b, scratchA);
        if (rb != b) load(rb, scratchB);
        store(rb, scratchA);
        if (rb != b) store(b, scratchB);
    }

  private:
    // Storage holds sample j at j - 1; j = 0 is no sample and is skipped.
    std::byte* at(uint64_t j) const { return data_ + (j - 1) * E; }
    uint64_t rowStart(uint64_t a, uint64_t b) const {
        return (a << (m_ - kTileBits)) | (b << kTileBits);
    }

    void load(uint64_t b, std::byte* tile) const {
        for (uint64_t a = 0; a < kTileSide; ++a) {
            const uint64_t j = rowStart(a, b);
            std::byte* row = tile + a * kTileSide * E;
            if (j == 0)
                std::memcpy(row + E, at(1), (kTileSide - 1) * E);
            else
                std::memcpy(row, at(j), kTileSide * E);
        }
    }

    // Row a' of tile b' takes column rev a' of the loaded tile, rows reversed.
    void store(uint64_t b, const std::byte* tile) const {
        for (uint64_t a = 0; a < kTileSide; ++a) {
            const uint64_t j = rowStart(a, b);
            const std::byte* column = tile + rev_[a] * E;
            uint64_t c = j == 0 ? 1 : 0;
            if constexpr (E < 8) {
                // Each element moved as one 8-byte word: the bytes past it
                // are the next element's, which the next move writes, and
                // the tile's buffer has room for the last word's excess.
                for (; c + 1 < kTileSide; ++c) {
                    uint64_t word;
                    std::memcpy(&word, column + rev_[c] * kTileSide * E, sizeof word);
                    std::memcpy(at(j + c), &word, sizeof word);
                }
            }
            for (; c < kTileSide; ++c) std::memcpy(at(j + c), column + rev_[c] * kTileSide * E, E);
        }
    }

    std::byte* data_;
    int m_;
    std::array<uint8_t, kTileSide> rev_{};
};

template <size_t E>
void permuteSmall(std::byte* data, int m) {
    const uint64_t n = uint64_t(1) << m;
    std::byte tmp[E];
    for (uint64_t j = 1; j < n; ++j) {
        const uint64_t r = reverseBits(j, m);
        if (j >= r) continue;
        std::memcpy(tmp, data + (j - 1) * E, E);
        std::memcpy(data + (j - 1) * E, data + (r - 1) * E, E);
        std::memcpy(data + (r - 1) * E, tmp, E);
    }
}

template <size_t E>
void permute(std::byte* data, int m) {
    if (m < 2 * kTileBits + 2) return permuteSmall<E>(data, m);
    const TiledReversal<E> reversal(data, m);
    const int64_t tiles = int64_t(1) << reversal.middleBits();
    std::vector<std::vector<std::byte>> scratch{size_t(workerCount())};
    parallelForBalanced(0, tiles, 64, [&](int w, int64_t b, int64_t e) {
        std::vector<std::byte>& first = scratch[size_t(w)];
        first.resize(2 * kTileSide * kTileSide * E + kTileSlack);
        std::byte* second = first.data() + kTileSide * kTileSide * E;
        for (int64_t t = b; t < e; ++t) reversal.swapPair(uint64_t(t), first.data(), second);
    });
}

}  // namespace

void permuteBitReversed(std::span<std::byte> elements, size_t elementBytes, int m) {
    assert(m >= 0 && m < 63);
    assert(elements.size() == ((uint64_t(1) << m) - 1) * elementBytes);
    switch (elementBytes) {
        case 6:
            return permute<6>(elements.data(), m);
        case 12:
            return permute<12>(elements.data(), m);
        default:
            assert(!"elements of 6 or 12 bytes");
    }
}

void sortedToGenerationOrder(PointCloud& cloud) {
    assert(cloud.attributeCount() == 0);
    const int m = std::countr_one(cloud.size());
    assert(cloud.size() == (uint64_t(1) << m) - 1);
    if (cloud.header().positions == PositionEncoding::UNorm16)
        permuteBitReversed(std::as_writable_bytes(cloud.unorm16()), 6, m);
    else
        permuteBitReversed(std::as_writable_bytes(cloud.float32()), 12, m);
}

}  // namespace mcvr
