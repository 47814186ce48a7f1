#include "core/sampling/chunk_shuffle.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include "core/sampling/counter_rng_x8.h"
#include "core/util/cpu_features.h"
#include "core/util/parallel.h"

// GCC 12 warns that its AVX-512 intrinsics read the undefined vector they
// start from, which the instructions never do.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace mcvr {
namespace {

constexpr uint64_t kShuffleStream = 7;

// Fisher-Yates over [first, first + n) with one counter-based draw per step;
// j = floor(u * (i + 1)) from 64 random bits (Lemire's multiply-high).
uint64_t swapPartner(const CounterRng& rng, uint64_t first, uint64_t i) {
    __extension__ typedef unsigned __int128 Wide;
    return uint64_t((Wide(rng.bits(first + i, kShuffleStream)) * (i + 1)) >> 64);
}

#define MCVR_V MCVR_TARGET_AVX512DQ

// The partners of steps i0, i0 - 1, .., i0 - 7 (i0 + 1 < 2^32), eight at a
// time: the high half of the 64 x 33-bit product from two 32-bit products.
MCVR_V void swapPartnersX8(const CounterRng& rng, uint64_t first, uint64_t i0, uint32_t* j) {
    const __m512i i =
        _mm512_sub_epi64(_mm512_set1_epi64(int64_t(i0)), _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0));
    const __m512i bits =
        bitsX8(rng, _mm512_add_epi64(i, _mm512_set1_epi64(int64_t(first))), kShuffleStream);
    const __m512i m = _mm512_add_epi64(i, _mm512_set1_epi64(1));
    const __m512i low = _mm512_srli_epi64(_mm512_mul_epu32(bits, m), 32);
    const __m512i high = _mm512_mul_epu32(_mm512_srli_epi64(bits, 32), m);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(j),
                        _mm512_cvtepi64_epi32(_mm512_srli_epi64(_mm512_add_epi64(high, low), 32)));
}

#undef MCVR_V

// The steps' partners a block at a time, ahead of the swaps, which then
// fetch each partner before it is needed: the swaps go anywhere in the
// chunk, and one waiting for its element after another leaves the
// processor idle. Chunks below 2^32 samples only.
template <class Swap>
void shuffleRangeX8(const CounterRng& rng, uint64_t first, uint64_t n, Swap&& swap,
                    const std::byte* data, size_t elementBytes) {
    constexpr int kBlock = 256, kAhead = 16;
    uint32_t partner[kBlock + kAhead];
    for (uint64_t top = n - 1; top >= 1;) {
        const int count = int(std::min<uint64_t>(kBlock, top));
        for (int b = 0; b < count; b += 8)
            swapPartnersX8(rng, first, top - uint64_t(b), partner + b);
        clearUpperVectorState();
        for (int b = 0; b < count; ++b) {
            if (b + kAhead < count)
                __builtin_prefetch(data + elementBytes * (first + partner[b + kAhead]), 1);
            const uint64_t i = top - uint64_t(b);
            if (partner[b] != i) swap(first + i, first + partner[b]);
        }
        top -= uint64_t(count);
    }
}

template <class Swap>
void shuffleRange(const CounterRng& rng, uint64_t first, uint64_t n, Swap&& swap) {
    for (uint64_t i = n; i-- > 1;)
        if (const uint64_t j = swapPartner(rng, first, i); j != i) swap(first + i, first + j);
}

// Calls shuffle(first, count) for every chunk, the chunks split over threads.
template <class Shuffle>
void forEachChunk(const PointCloud& cloud, Shuffle&& shuffle) {
    const uint64_t n = cloud.size(), chunk = cloud.header().chunkSamples;
    const int64_t chunks = int64_t((n + chunk - 1) / chunk);
    parallelFor(0, chunks, 1, [&](int, int64_t b, int64_t e) {
        for (int64_t c = b; c < e; ++c) {
            const uint64_t first = uint64_t(c) * chunk;
            shuffle(first, std::min(chunk, n - first));
        }
    });
}

// Positions only, as samplers make them: elements of E bytes moved whole.
// The chunk was written long before and is out of the caches; its swaps go
// anywhere in it, so it is fetched first, line by line, at streaming speed.
template <size_t E>
void shufflePositions(std::byte* data, const PointCloud& cloud, const CounterRng& rng,
                      bool vector) {
    forEachChunk(cloud, [&](uint64_t first, uint64_t count) {
        for (uint64_t b = first * E; b < (first + count) * E; b += 64)
            __builtin_prefetch(data + b, 1);
        const auto swap = [&](uint64_t i, uint64_t j) {
            std::byte a[E];
            std::memcpy(a, data + E * i, E);
            std::memcpy(data + E * i, data + E * j, E);
            std::memcpy(data + E * j, a, E);
        };
        if (vector && count <= (uint64_t(1) << 32) - 1)
            shuffleRangeX8(rng, first, count, swap, data, E);
        else
            shuffleRange(rng, first, count, swap);
    });
}

}  // namespace

void shuffleWithinChunks(PointCloud& cloud, uint64_t seed, bool vectorLoops) {
    const bool vector = vectorLoops && hasAvx512Dq();
    const CounterRng rng(seed ^ 0x5bf03635d1e6a7c1ull);
    const auto unorm = cloud.unorm16();
    const auto floats = cloud.float32();
    if (cloud.attributeCount() == 0) {
        if (!unorm.empty())
            return shufflePositions<6>(std::as_writable_bytes(unorm).data(), cloud, rng, vector);
        return shufflePositions<12>(std::as_writable_bytes(floats).data(), cloud, rng, vector);
    }
    forEachChunk(cloud, [&](uint64_t first, uint64_t count) {
        shuffleRange(rng, first, count, [&](uint64_t i, uint64_t j) {
            if (!unorm.empty())
                std::swap_ranges(&unorm[3 * i], &unorm[3 * i] + 3, &unorm[3 * j]);
            else
                std::swap_ranges(&floats[3 * i], &floats[3 * i] + 3, &floats[3 * j]);
            for (size_t a = 0; a < cloud.attributeCount(); ++a) {
                const auto bytes = cloud.attribute(a);
                const size_t s = size_t(cloud.attributeStride(a));
                std::swap_ranges(&bytes[s * i], &bytes[s * i] + s, &bytes[s * j]);
            }
        });
    });
}

}  // namespace mcvr
