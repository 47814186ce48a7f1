#include "core/render/accumulator.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <numeric>
#include <string>
#include <type_traits>

#include <immintrin.h>

#include "core/render/pixel_map.h"
#include "core/util/cpu_features.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

/// Blocks below this stay on one thread: a worker's count image costs a pass
/// over all pixels to merge, which must stay small next to its samples.
int64_t parallelGrain(ImageSize size) {
    return std::max<int64_t>(int64_t(1) << 16, 2 * size.pixels());
}

/// Continuous pixel coordinates of one stored position: 6 multiply-adds
/// (plus 3 and a divide for perspective); false when a perspective map
/// drops the point. The one projection of both scatter loops below.
template <typename Stored, bool Perspective>
[[gnu::always_inline]] inline bool project(const PixelMap& map, const Stored* q, double& x,
                                           double& y) {
    const std::array<double, 12>& m = map.m;
    const double a = q[0], b = q[1], c = q[2];
    x = m[0] * a + m[1] * b + m[2] * c + m[3];
    y = m[4] * a + m[5] * b + m[6] * c + m[7];
    if constexpr (Perspective) {
        const double z = m[8] * a + m[9] * b + m[10] * c + m[11];
        if (!(z > map.nearDepth)) return false;
        const double inv = 1.0 / z;
        x *= inv;
        y *= inv;
    }
    return true;
}

/// The inner loop: the projection, a bounds check in floating point (which
/// also rejects NaN and makes the truncating conversion a floor) and one
/// increment.
template <typename Stored, bool Perspective>
void scatter(const Stored* q, int64_t n, const PixelMap& map, ImageSize size, uint32_t* counts) {
    const double w = size.width, h = size.height;
    const int64_t stride = size.width;
    for (int64_t k = 0; k < n; ++k, q += 3) {
        double x, y;
        if (!project<Stored, Perspective>(map, q, x, y)) continue;
        if (x >= 0.0 && x < w && y >= 0.0 && y < h)
            ++counts[static_cast<int64_t>(y) * stride + static_cast<int64_t>(x)];
    }
}

void scatterBlock(const PositionBlock& block, int64_t begin, int64_t end, const PixelMap& map,
                  ImageSize size, uint32_t* counts) {
    const int64_t n = end - begin;
    if (block.encoding == PositionEncoding::UNorm16) {
        const uint16_t* q = block.unorm16 + 3 * begin;
        if (map.perspective)
            scatter<uint16_t, true>(q, n, map, size, counts);
        else
            scatter<uint16_t, false>(q, n, map, size, counts);
    } else {
        const float* q = block.float32 + 3 * begin;
        if (map.perspective)
            scatter<float, true>(q, n, map, size, counts);
        else
            scatter<float, false>(q, n, map, size, counts);
    }
}

// The batched scatter of addChunks. Set-coded batches come in curve
// order, where consecutive samples often land in the same pixel, and then
// every increment waits for the one before it. So the batch is first
// projected to pixel indices (the same arithmetic as scatter(), so the same
// pixels; samples outside the image go to the extra slot W*H), then counted
// in kStreams interleaved runs that lie far apart on the curve.
constexpr int kStreams = 8;

template <typename Stored, bool Perspective>
void pixelIndices(const Stored* q, int n, const PixelMap& map, ImageSize size, uint32_t* index) {
    const double w = size.width, h = size.height;
    const int64_t stride = size.width;
    const uint32_t outside = uint32_t(size.pixels());
    for (int k = 0; k < n; ++k) {
        double x, y;
        bool inside = project<Stored, Perspective>(map, q + 3 * k, x, y);
        inside = inside && x >= 0.0 && x < w && y >= 0.0 && y < h;
        // Converted only when inside, where the result is in range.
        const int64_t pixel = int64_t(inside ? y : 0.0) * stride + int64_t(inside ? x : 0.0);
        index[k] = inside ? uint32_t(pixel) : outside;
    }
}

#define MCVR_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl")))
// GCC 12 warns that its AVX-512 intrinsics read the undefined vector they
// start from (maybe-uninitialized), which the instructions never do.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// One row of the orthographic map over eight samples, in the order of
// scatter()'s expression, ((m0 a + m1 b) + m2 c) + m3. The forms with an
// explicit rounding are never contracted into fused multiply-adds, so
// every rounding is the same as scatter()'s.
MCVR_AVX512 inline __m512d rowAvx512(const double* m, __m512d a, __m512d b, __m512d c) {
    constexpr int kNearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
    __m512d r =
        _mm512_add_round_pd(_mm512_mul_round_pd(_mm512_set1_pd(m[0]), a, kNearest),
                            _mm512_mul_round_pd(_mm512_set1_pd(m[1]), b, kNearest), kNearest);
    r = _mm512_add_round_pd(r, _mm512_mul_round_pd(_mm512_set1_pd(m[2]), c, kNearest), kNearest);
    return _mm512_add_round_pd(r, _mm512_set1_pd(m[3]), kNearest);
}

MCVR_AVX512 inline __m512d coordinate(__m512i xyz, int axis) {
    const __m128i words = axis == 0   ? _mm512_castsi512_si128(xyz)
                          : axis == 1 ? _mm512_extracti32x4_epi32(xyz, 1)
                                      : _mm512_extracti32x4_epi32(xyz, 2);
    return _mm512_cvtepi32_pd(_mm256_cvtepu16_epi32(words));
}

// The orthographic unorm16 case, eight samples at a time: one masked load
// of their 24 coordinates, one word permutation to (x, y, z) columns.
MCVR_AVX512 void orthoIndicesAvx512(const uint16_t* q, int n, const PixelMap& map, ImageSize size,
                                    uint32_t* index) {
    alignas(64) int16_t order[32] = {};
    for (int i = 0; i < 8; ++i)
        for (int a = 0; a < 3; ++a) order[8 * a + i] = int16_t(3 * i + a);
    const __m512i columns = _mm512_load_si512(order);
    const __m512d zero = _mm512_setzero_pd();
    const __m512d w = _mm512_set1_pd(size.width), h = _mm512_set1_pd(size.height);
    const __m256i stride = _mm256_set1_epi32(size.width);
    const __m256i outside = _mm256_set1_epi32(int(size.pixels()));
    int k = 0;
    for (; k + 8 <= n; k += 8) {
        const __m512i xyz =
            _mm512_permutexvar_epi16(columns, _mm512_maskz_loadu_epi16(0xffffff, q + 3 * k));
        const __m512d a = coordinate(xyz, 0), b = coordinate(xyz, 1), c = coordinate(xyz, 2);
        const __m512d x = rowAvx512(&map.m[0], a, b, c);
        const __m512d y = rowAvx512(&map.m[4], a, b, c);
        const __mmask8 inside =
            _mm512_cmp_pd_mask(x, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(x, w, _CMP_LT_OQ) &
            _mm512_cmp_pd_mask(y, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(y, h, _CMP_LT_OQ);
        // Truncation of the coordinates inside, which are >= 0: their floor.
        const __m256i pixel = _mm256_add_epi32(_mm256_mullo_epi32(_mm512_cvttpd_epi32(y), stride),
                                               _mm512_cvttpd_epi32(x));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(index + k),
                            _mm256_mask_blend_epi32(inside, outside, pixel));
    }
    pixelIndices<uint16_t, false>(q + 3 * k, n - k, map, size, index + k);
}

#pragma GCC diagnostic pop
#undef MCVR_AVX512

template <typename Stored, bool Perspective>
void projectBatch(const Stored* q, int n, const PixelMap& map, ImageSize size, uint32_t* index) {
    if constexpr (std::is_same_v<Stored, uint16_t> && !Perspective)
        if (hasAvx512()) {
            orthoIndicesAvx512(q, n, map, size, index);
            return clearUpperVectorState();
        }
    pixelIndices<Stored, Perspective>(q, n, map, size, index);
}

void countIndices(const uint32_t* index, int n, uint32_t* counts) {
    const int run = n / kStreams;
    for (int j = 0; j < run; ++j)
        for (int s = 0; s < kStreams; ++s) ++counts[index[s * run + j]];
    for (int k = run * kStreams; k < n; ++k) ++counts[index[k]];
}

// Counts a batch of at most ChunkDecoder::kPositionBatch samples into a
// worker image of W*H + 1 counts.
void scatterBatch(const PositionBlock& block, const PixelMap& map, ImageSize size,
                  uint32_t* counts) {
    uint32_t index[ChunkDecoder::kPositionBatch];
    const int n = int(block.count);
    assert(block.count <= ChunkDecoder::kPositionBatch);
    if (block.encoding == PositionEncoding::UNorm16) {
        if (map.perspective)
            projectBatch<uint16_t, true>(block.unorm16, n, map, size, index);
        else
            projectBatch<uint16_t, false>(block.unorm16, n, map, size, index);
    } else {
        if (map.perspective)
            projectBatch<float, true>(block.float32, n, map, size, index);
        else
            projectBatch<float, false>(block.float32, n, map, size, index);
    }
    countIndices(index, n, counts);
}

void checkBlock(const PositionBlock& block) {
    if (block.count == 0) return;
    const bool unorm = block.encoding == PositionEncoding::UNorm16;
    if ((unorm ? static_cast<const void*>(block.unorm16) : block.float32) == nullptr)
        throw ArgumentError("position block of " + std::to_string(block.count) + " " +
                            encodingName(block.encoding) +
                            " samples has no data for that encoding");
}

}  // namespace

Accumulator::Accumulator(ImageSize size) : size_(size) {
    if (size.width < 1 || size.height < 1 || size.width > kMaxImageSide ||
        size.height > kMaxImageSide)
        throw ArgumentError("image size " + toString(size) + ": each side must be from 1 to " +
                            std::to_string(kMaxImageSide) + " pixels");
    counts_.assign(static_cast<size_t>(size.pixels()), 0);
}

Accumulator Accumulator::fromCounts(ImageSize size, std::vector<uint32_t> counts, uint64_t total) {
    Accumulator acc(size);
    if (counts.size() != acc.counts_.size())
        throw ArgumentError("saved counts hold " + std::to_string(counts.size()) +
                            " pixels but a " + toString(size) + " image needs " +
                            std::to_string(acc.counts_.size()));
    const uint64_t sum = std::accumulate(counts.begin(), counts.end(), uint64_t(0));
    if (sum > total)
        throw ArgumentError("saved counts sum to " + std::to_string(sum) +
                            " samples but the saved total is " + std::to_string(total) +
                            ": the counts and the total do not belong together");
    acc.overflowed_ = std::find(counts.begin(), counts.end(), kMaxCount) != counts.end();
    acc.counts_ = std::move(counts);
    acc.total_ = total;
    return acc;
}

void Accumulator::add(const CloudHeader& header, const PositionBlock& block, const Camera& camera) {
    if (camera.size() != size_)
        throw ArgumentError("camera renders " + toString(camera.size()) +
                            " pixels but the accumulator holds a " + toString(size_) + " image");
    checkBlock(block);
    // A worker's own count image cannot wrap within a piece of < 2^32 samples.
    for (uint64_t first = 0; first < block.count; first += kMaxCount) {
        const uint64_t n = std::min<uint64_t>(kMaxCount, block.count - first);
        addPiece(header, block.subblock(first, n), camera);
    }
}

void Accumulator::addPiece(const CloudHeader& header, const PositionBlock& block,
                           const Camera& camera) {
    const PixelMap map = PixelMap::forPositions(header, block.encoding, camera);
    // While M stays below 2^32 no pixel can reach kMaxCount: count straight
    // into counts_ and merge with plain adds.
    const bool direct = total_ + block.count <= kMaxCount;
    used_.assign(static_cast<size_t>(workerCount()), 0);
    if (scratch_.size() < used_.size()) scratch_.resize(used_.size());
    parallelFor(0, static_cast<int64_t>(block.count), parallelGrain(size_),
                [&](int worker, int64_t begin, int64_t end) {
                    uint32_t* counts = workerCounts(worker, direct);
                    scatterBlock(block, begin, end, map, size_, counts);
                });
    mergeWorkers(direct);
    total_ += block.count;
}

void Accumulator::addChunks(const ChunkDecoder& decoder, std::span<const ChunkBytes> chunks,
                            const Camera& camera) {
    if (camera.size() != size_)
        throw ArgumentError("camera renders " + toString(camera.size()) +
                            " pixels but the accumulator holds a " + toString(size_) + " image");
    const CloudHeader& header = decoder.header();
    const PixelMap map = PixelMap::forPositions(header, header.positions, camera);
    // A worker's own count image cannot wrap within a group of < 2^32 samples.
    const size_t group =
        std::max<size_t>(1, kMaxCount / std::max<uint32_t>(header.chunkSamples, 1));
    for (size_t first = 0; first < chunks.size(); first += group)
        addChunkGroup(decoder, chunks.subspan(first, std::min(group, chunks.size() - first)), map);
}

void Accumulator::addChunkGroup(const ChunkDecoder& decoder, std::span<const ChunkBytes> chunks,
                                const PixelMap& map) {
    // Every worker counts into its own image, merged only once all its
    // chunks decoded, so that a bad chunk leaves counts_ untouched.
    used_.assign(static_cast<size_t>(workerCount()), 0);
    if (scratch_.size() < used_.size()) scratch_.resize(used_.size());
    std::vector<uint64_t> added(used_.size(), 0);
    try {
        parallelFor(0, int64_t(chunks.size()), 1, [&](int worker, int64_t begin, int64_t end) {
            uint32_t* counts = workerCounts(worker, false);
            uint64_t samples = 0;
            const auto project = [&](const PositionBlock& block) {
                // Plain chunks come whole; set-coded ones in batches.
                for (uint64_t b = 0; b < block.count; b += ChunkDecoder::kPositionBatch)
                    scatterBatch(block.subblock(b, std::min<uint64_t>(ChunkDecoder::kPositionBatch,
                                                                      block.count - b)),
                                 map, size_, counts);
                samples += block.count;
            };
            for (int64_t c = begin; c < end; ++c)
                decoder.visitPositions(chunks[size_t(c)].bytes, chunks[size_t(c)].index, project);
            added[size_t(worker)] = samples;
        });
    } catch (...) {
        discardWorkers();
        throw;
    }
    const uint64_t samples = std::accumulate(added.begin(), added.end(), uint64_t(0));
    mergeWorkers(total_ + samples <= kMaxCount);
    total_ += samples;
}

uint32_t* Accumulator::workerCounts(int worker, bool direct) {
    // Called concurrently, each worker touching only its own slots.
    const size_t w = static_cast<size_t>(worker);
    assert(w < used_.size());
    if (direct && w == 0) return counts_.data();
    used_[w] = 1;
    // One slot more than the image: where addChunks counts samples outside it.
    if (scratch_[w].empty()) scratch_[w].assign(counts_.size() + 1, 0);
    return scratch_[w].data();
}

void Accumulator::mergeWorkers(bool direct) {
    for (size_t w = 0; w < used_.size(); ++w) {
        if (!used_[w]) continue;
        uint32_t* s = scratch_[w].data();
        uint32_t* c = counts_.data();
        const size_t n = counts_.size();
        if (direct) {
            for (size_t i = 0; i < n; ++i) c[i] += s[i];
        } else {
            bool saturated = false;
            for (size_t i = 0; i < n; ++i) {
                const uint32_t sum = c[i] + s[i];
                const bool wrapped = sum < c[i];
                saturated |= wrapped;
                c[i] = wrapped ? kMaxCount : sum;
            }
            overflowed_ |= saturated;
        }
        std::fill(scratch_[w].begin(), scratch_[w].end(), 0u);
    }
}

void Accumulator::discardWorkers() {
    for (size_t w = 0; w < used_.size(); ++w)
        if (used_[w]) std::fill(scratch_[w].begin(), scratch_[w].end(), 0u);
}

std::vector<float> Accumulator::intensity() const {
    std::vector<float> out(counts_.size(), 0.0f);
    if (total_ == 0) return out;
    const double m = static_cast<double>(total_);
    for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(counts_[i] / m);
    return out;
}

void Accumulator::reset() {
    std::fill(counts_.begin(), counts_.end(), 0u);
    total_ = 0;
    overflowed_ = false;
}

}  // namespace mcvr
