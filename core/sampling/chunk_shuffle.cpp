#include "core/sampling/chunk_shuffle.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include "core/sampling/counter_rng.h"
#include "core/util/parallel.h"

namespace mcvr {
namespace {

// Fisher-Yates over [first, first + n) with one counter-based draw per step;
// j = floor(u * (i + 1)) from 64 random bits (Lemire's multiply-high).
template <class Swap>
void shuffleRange(const CounterRng& rng, uint64_t first, uint64_t n, Swap&& swap) {
    for (uint64_t i = n; i-- > 1;) {
        __extension__ typedef unsigned __int128 Wide;
        const uint64_t j = uint64_t((Wide(rng.bits(first + i, 7)) * (i + 1)) >> 64);
        if (j != i) swap(first + i, first + j);
    }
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
void shufflePositions(std::byte* data, const PointCloud& cloud, const CounterRng& rng) {
    forEachChunk(cloud, [&](uint64_t first, uint64_t count) {
        for (uint64_t b = first * E; b < (first + count) * E; b += 64)
            __builtin_prefetch(data + b, 1);
        shuffleRange(rng, first, count, [&](uint64_t i, uint64_t j) {
            std::byte a[E];
            std::memcpy(a, data + E * i, E);
            std::memcpy(data + E * i, data + E * j, E);
            std::memcpy(data + E * j, a, E);
        });
    });
}

}  // namespace

void shuffleWithinChunks(PointCloud& cloud, uint64_t seed) {
    const CounterRng rng(seed ^ 0x5bf03635d1e6a7c1ull);
    const auto unorm = cloud.unorm16();
    const auto floats = cloud.float32();
    if (cloud.attributeCount() == 0) {
        if (!unorm.empty())
            return shufflePositions<6>(std::as_writable_bytes(unorm).data(), cloud, rng);
        return shufflePositions<12>(std::as_writable_bytes(floats).data(), cloud, rng);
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
