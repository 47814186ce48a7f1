#include "core/render/accumulator.h"

#include <algorithm>
#include <cassert>
#include <numeric>
#include <string>
#include <type_traits>

#include <immintrin.h>

#include "core/render/pixel_map.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

/// Blocks below this stay on one thread: a worker's count image costs a pass
/// over all pixels to merge, which must stay small next to its samples.
int64_t parallelGrain(ImageSize size) {
    return std::max<int64_t>(int64_t(1) << 16, 2 * size.pixels());
}

/// The inner loop: per sample 6 multiply-adds (plus 3 and a divide for
/// perspective), a bounds check in floating point (which also rejects NaN and
/// makes the truncating conversion a floor) and one increment.
template <typename Stored, bool Perspective>
void scatter(const Stored* q, int64_t n, const PixelMap& map, ImageSize size, uint32_t* counts) {
    const double m0 = map.m[0], m1 = map.m[1], m2 = map.m[2], m3 = map.m[3];
    const double m4 = map.m[4], m5 = map.m[5], m6 = map.m[6], m7 = map.m[7];
    const double m8 = map.m[8], m9 = map.m[9], m10 = map.m[10], m11 = map.m[11];
    const double nearDepth = map.nearDepth;
    const double w = size.width, h = size.height;
    const int64_t stride = size.width;
    for (int64_t k = 0; k < n; ++k, q += 3) {
        const double a = q[0], b = q[1], c = q[2];
        double x = m0 * a + m1 * b + m2 * c + m3;
        double y = m4 * a + m5 * b + m6 * c + m7;
        if constexpr (Perspective) {
            const double z = m8 * a + m9 * b + m10 * c + m11;
            if (!(z > nearDepth)) continue;
            const double inv = 1.0 / z;
            x *= inv;
            y *= inv;
        }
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
    const double m0 = map.m[0], m1 = map.m[1], m2 = map.m[2], m3 = map.m[3];
    const double m4 = map.m[4], m5 = map.m[5], m6 = map.m[6], m7 = map.m[7];
    const double m8 = map.m[8], m9 = map.m[9], m10 = map.m[10], m11 = map.m[11];
    const double nearDepth = map.nearDepth;
    const double w = size.width, h = size.height;
    const int64_t stride = size.width;
    const uint32_t outside = uint32_t(size.pixels());
    for (int k = 0; k < n; ++k) {
        const double a = q[3 * k], b = q[3 * k + 1], c = q[3 * k + 2];
        double x = m0 * a + m1 * b + m2 * c + m3;
        double y = m4 * a + m5 * b + m6 * c + m7;
        bool inside = true;
        if constexpr (Perspective) {
            const double z = m8 * a + m9 * b + m10 * c + m11;
            inside = z > nearDepth;
            const double inv = 1.0 / (inside ? z : 1.0);
            x *= inv;
            y *= inv;
        }
        inside = inside & (x >= 0.0) & (x < w) & (y >= 0.0) & (y < h);
        // Converted only when inside, where the result is in range.
        const int64_t pixel = int64_t(inside ? y : 0.0) * stride + int64_t(inside ? x : 0.0);
        index[k] = inside ? uint32_t(pixel) : outside;
    }
}

// One row of the orthographic map over four samples, in the order of
// scatter()'s expression, ((m0 a + m1 b) + m2 c) + m3: AVX2 has no fused
// multiply-add, so every rounding is the same.
__attribute__((target("avx2"))) inline __m256d rowAvx2(const double* m, __m256d a, __m256d b,
                                                       __m256d c) {
    __m256d r = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(m[0]), a),
                              _mm256_mul_pd(_mm256_set1_pd(m[1]), b));
    r = _mm256_add_pd(r, _mm256_mul_pd(_mm256_set1_pd(m[2]), c));
    return _mm256_add_pd(r, _mm256_set1_pd(m[3]));
}

// Pixel indices of four samples (whose coordinates are int32 lanes).
__attribute__((target("avx2"))) inline __m128i indicesAvx2(const PixelMap& map, __m128i a,
                                                           __m128i b, __m128i c, __m256d w,
                                                           __m256d h, __m128i stride,
                                                           __m128i outside) {
    const __m256d da = _mm256_cvtepi32_pd(a), db = _mm256_cvtepi32_pd(b),
                  dc = _mm256_cvtepi32_pd(c);
    const __m256d x = rowAvx2(&map.m[0], da, db, dc);
    const __m256d y = rowAvx2(&map.m[4], da, db, dc);
    const __m256d zero = _mm256_setzero_pd();
    const __m256d inside = _mm256_and_pd(
        _mm256_and_pd(_mm256_cmp_pd(x, zero, _CMP_GE_OQ), _mm256_cmp_pd(x, w, _CMP_LT_OQ)),
        _mm256_and_pd(_mm256_cmp_pd(y, zero, _CMP_GE_OQ), _mm256_cmp_pd(y, h, _CMP_LT_OQ)));
    // Truncation of the coordinates inside, which are >= 0: their floor.
    const __m128i pixel =
        _mm_add_epi32(_mm_mullo_epi32(_mm256_cvttpd_epi32(y), stride), _mm256_cvttpd_epi32(x));
    // The 64-bit lane masks narrowed to 32 bits.
    const __m128i keep = _mm256_cvtpd_epi32(_mm256_and_pd(inside, _mm256_set1_pd(-1.0)));
    return _mm_blendv_epi8(outside, pixel, keep);
}

// The orthographic unorm16 case, eight samples at a time: the three
// coordinates of each come in one gather each (32 bits read at every
// sixth byte, the upper 16 bits masked off).
__attribute__((target("avx2"))) void orthoIndicesAvx2(const uint16_t* q, int n, const PixelMap& map,
                                                      ImageSize size, uint32_t* index) {
    const __m256d w = _mm256_set1_pd(size.width), h = _mm256_set1_pd(size.height);
    const __m128i stride = _mm_set1_epi32(size.width);
    const __m128i outside = _mm_set1_epi32(int(size.pixels()));
    const __m256i offsets = _mm256_setr_epi32(0, 6, 12, 18, 24, 30, 36, 42);
    const __m256i low = _mm256_set1_epi32(0xffff);
    const char* bytes = reinterpret_cast<const char*>(q);
    // The gathers take byte offsets from an int pointer that is never dereferenced as such.
    const auto lanes = [](const char* p) { return reinterpret_cast<const int*>(p); };
    int k = 0;
    // Sample k + 7's last gather reads 2 bytes past it: stop before the last sample.
    for (; k + 8 < n; k += 8) {
        const char* p = bytes + 6 * k;
        const __m256i a = _mm256_and_si256(_mm256_i32gather_epi32(lanes(p), offsets, 1), low);
        const __m256i b = _mm256_and_si256(_mm256_i32gather_epi32(lanes(p + 2), offsets, 1), low);
        const __m256i c = _mm256_and_si256(_mm256_i32gather_epi32(lanes(p + 4), offsets, 1), low);
        for (int half = 0; half < 2; ++half) {
            const __m128i ha = half ? _mm256_extracti128_si256(a, 1) : _mm256_castsi256_si128(a);
            const __m128i hb = half ? _mm256_extracti128_si256(b, 1) : _mm256_castsi256_si128(b);
            const __m128i hc = half ? _mm256_extracti128_si256(c, 1) : _mm256_castsi256_si128(c);
            _mm_storeu_si128(reinterpret_cast<__m128i*>(index + k + 4 * half),
                             indicesAvx2(map, ha, hb, hc, w, h, stride, outside));
        }
    }
    pixelIndices<uint16_t, false>(q + 3 * k, n - k, map, size, index + k);
}

template <typename Stored, bool Perspective>
void projectBatch(const Stored* q, int n, const PixelMap& map, ImageSize size, uint32_t* index) {
    static const bool avx2 = __builtin_cpu_supports("avx2");
    if constexpr (std::is_same_v<Stored, uint16_t> && !Perspective)
        if (avx2) return orthoIndicesAvx2(q, n, map, size, index);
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
