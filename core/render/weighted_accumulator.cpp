#include "core/render/weighted_accumulator.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include <immintrin.h>

#include "core/render/band_splats.h"
#include "core/render/pixel_indices.h"
#include "core/render/pixel_map.h"
#include "core/render/sample_weights.h"
#include "core/render/weighted_cells.h"
#include "core/shading/normal_encoding.h"
#include "core/shading/shading_table.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

/// Blocks below this stay on one thread: merging a worker's image costs a
/// pass over all pixels, which must stay small next to its samples.
int64_t parallelGrain(ImageSize size) {
    return std::max<int64_t>(int64_t(1) << 16, 2 * size.pixels());
}

/// Pixels below which a merge of worker images stays on one thread.
constexpr int64_t kMergeGrain = int64_t(1) << 17;

/// Everything the inner loops read besides the samples.
struct ScatterParams {
    PixelIndexer indexer;
    SampleWeights weights;
    const float* table;  // 4 floats per normal code, when shading
    int channels;
};

/// A block's samples for scatterSamples: the weights of sample k are its
/// shading factors (the table's entries end in 1) times its factors
/// (d, d, d, inside), or those factors alone.
template <int Stride>
struct BlockSamples {
    const uint32_t* index;
    const uint8_t* normals;
    const float* factors;
    const float* table;

    uint32_t pixel(int k) const { return index[k]; }
    __m128 weight(int k) const {
        if constexpr (Stride == 4)
            return _mm_mul_ps(_mm_loadu_ps(table + 4 * size_t(loadOct16(normals + 2 * k))),
                              _mm_loadu_ps(factors + 4 * k));
        else
            return _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(factors + 2 * k)));
    }
};

/// Projects samples [0, n) at q a block at a time, with their factors
/// (`stride` floats a sample), and hands each block to visit(index,
/// factors, m, first).
template <typename Stored, typename Visit>
void forEachBlock(const Stored* q, int64_t n, const ScatterParams& p, int stride, Visit&& visit) {
    alignas(64) uint32_t index[kPixelBlock];
    alignas(64) float factors[4 * kPixelBlock];
    for (int64_t first = 0; first < n; first += kPixelBlock) {
        const int m = int(std::min<int64_t>(kPixelBlock, n - first));
        const Stored* block = q + 3 * first;
        p.indexer.project(block, m, index);
        p.weights.fill(block, index, m, p.indexer.outside(), stride, factors);
        visit(index, factors, m, first);
    }
}

/// Projects, weights and adds samples [0, n) at q, a block at a time.
template <typename Stored>
void scatterRange(const Stored* q, const uint8_t* normals, int64_t n, const ScatterParams& p,
                  CellImage& out) {
    forEachBlock(
        q, n, p, out.stride,
        [&](const uint32_t* index, const float* factors, int m, int64_t first) {
            if (p.channels == 3)
                scatterSamples<4>(BlockSamples<4>{index, normals + 2 * first, factors, p.table}, m,
                                  out);
            else
                scatterSamples<2>(BlockSamples<2>{index, nullptr, factors, nullptr}, m, out);
        });
}

/// Whole-image partial images beyond this (all workers together) would not
/// stay in the last-level cache beside the samples streaming through it:
/// larger images are splatted band by band. Below it the whole-image way
/// wins, as bucketing costs a second pass over every sample.
constexpr int64_t kCachedImageBytes = int64_t(16) << 20;

/// Projects samples [0, n) at q into the bands of their pixels.
template <typename Stored>
void bucketRange(const Stored* q, const uint8_t* normals, int64_t n, const ScatterParams& p,
                 BandBuckets& out) {
    const uint32_t outside = p.indexer.outside();
    forEachBlock(
        q, n, p, 2, [&](const uint32_t* index, const float* factors, int m, int64_t first) {
            for (int k = 0; k < m; ++k)
                if (index[k] != outside)
                    out.add(index[k], normals ? loadOct16(normals + 2 * (first + k)) : uint16_t(0),
                            factors[2 * k]);
        });
}

/// The banded way: every worker's samples into their bands (the same
/// static split as the whole-image way, so that each band gets each
/// worker's samples in the same order), then the bands into the totals.
void addInBands(const ScatterParams& p, const PositionBlock& block, const uint8_t* normals,
                BandSplatter& bands, std::span<uint64_t> counts, std::span<double> sums,
                std::array<double, 3>& squares) {
    bands.reset(workerCount(), int64_t(counts.size()));
    parallelFor(0, static_cast<int64_t>(block.count), parallelGrain(p.indexer.size()),
                [&](int w, int64_t begin, int64_t end) {
                    BandBuckets& out = bands.worker(w);
                    const uint8_t* n = normals ? normals + 2 * begin : nullptr;
                    if (block.encoding == PositionEncoding::UNorm16)
                        bucketRange(block.unorm16 + 3 * begin, n, end - begin, p, out);
                    else
                        bucketRange(block.float32 + 3 * begin, n, end - begin, p, out);
                });
    BandTotals totals{counts, sums, p.channels, {}};
    bands.splat(p.table, totals);
    for (const auto& band : totals.squares)
        for (size_t c = 0; c < 3; ++c) squares[c] += band[c];
}

void checkSize(ImageSize size, int channels) {
    if (size.width < 1 || size.height < 1 || size.width > kMaxImageSide ||
        size.height > kMaxImageSide)
        throw ArgumentError("image size " + toString(size) + ": each side must be from 1 to " +
                            std::to_string(kMaxImageSide) + " pixels");
    if (channels != 1 && channels != 3)
        throw ArgumentError("a weighted image has 1 (depth-cued) or 3 (shaded) channels, not " +
                            std::to_string(channels));
}

void checkInputs(const PositionBlock& block, std::span<const uint8_t> normals, int channels,
                 const SampleWeighting& weighting) {
    if (channels == 3 && !weighting.shading)
        throw ArgumentError("a three-channel image needs shading: the weighting has no table");
    if (channels == 1 && weighting.shading)
        throw ArgumentError("a one-channel image is depth-cued only: the weighting shades");
    validateDepthCue(weighting.depthCue);
    checkPositionBlock(block);
    if (block.count == 0) return;
    if (channels == 3 && normals.size() < 2 * block.count)
        throw ArgumentError("shading " + std::to_string(block.count) + " samples needs " +
                            std::to_string(2 * block.count) + " bytes of normals, got " +
                            std::to_string(normals.size()));
}

}  // namespace

struct WeightedAccumulator::Worker {
    std::vector<float> cells;   // (W*H + 1) * stride, zero between calls (CellImage)
    std::vector<double> spill;  // W*H * stride totals of full runs, allocated on first need
    std::array<double, 3> squares{};
    bool used = false;
    bool spilled = false;
};

WeightedAccumulator::WeightedAccumulator(ImageSize size, int channels)
    : size_(size), channels_(channels) {
    checkSize(size, channels);
    counts_.assign(static_cast<size_t>(size.pixels()), 0);
    sums_.assign(static_cast<size_t>(size.pixels() * channels), 0.0);
}

WeightedAccumulator::WeightedAccumulator(WeightedAccumulator&&) noexcept = default;
WeightedAccumulator& WeightedAccumulator::operator=(WeightedAccumulator&&) noexcept = default;
WeightedAccumulator::~WeightedAccumulator() = default;

void WeightedAccumulator::add(const CloudHeader& header, const PositionBlock& block,
                              std::span<const uint8_t> normals, const Camera& camera,
                              const SampleWeighting& weighting) {
    if (camera.size() != size_)
        throw ArgumentError("camera renders " + toString(camera.size()) +
                            " pixels but the accumulator holds a " + toString(size_) + " image");
    checkInputs(block, normals, channels_, weighting);
    // A worker's uint32 counts cannot wrap within a piece of < 2^32 samples.
    constexpr uint64_t kPiece = 0xFFFFFFFFu;
    for (uint64_t first = 0; first < block.count; first += kPiece) {
        const uint64_t n = std::min<uint64_t>(kPiece, block.count - first);
        const auto piece = channels_ == 3 ? normals.subspan(2 * first, 2 * n) : normals;
        addPiece(header, block.subblock(first, n), piece, camera, weighting);
    }
}

void WeightedAccumulator::addPiece(const CloudHeader& header, const PositionBlock& block,
                                   std::span<const uint8_t> normals, const Camera& camera,
                                   const SampleWeighting& weighting) {
    const ScatterParams p{
        PixelIndexer(PixelMap::forPositions(header, block.encoding, camera), size_),
        SampleWeights(header, block.encoding, camera, weighting.depthCue),
        weighting.shading ? weighting.shading->data() : nullptr, channels_};
    const uint8_t* normalBytes = channels_ == 3 ? normals.data() : nullptr;
    const int stride = factorStride(channels_);
    const int64_t imageBytes = (size_.pixels() + 1) * stride * int64_t(sizeof(float));
    if (imageBytes * workerCount() > kCachedImageBytes) {
        if (!bands_) bands_ = std::make_unique<BandSplatter>();
        addInBands(p, block, normalBytes, *bands_, counts_, sums_, squares_);
        total_ += block.count;
        return;
    }
    while (workers_.size() < size_t(workerCount())) workers_.push_back(std::make_unique<Worker>());
    // A static split: the sums depend on which samples each worker adds.
    parallelFor(0, static_cast<int64_t>(block.count), parallelGrain(size_),
                [&](int w, int64_t begin, int64_t end) {
                    Worker& worker = *workers_[size_t(w)];
                    if (worker.cells.empty())
                        worker.cells.assign((counts_.size() + 1) * size_t(stride), 0.0f);
                    worker.used = true;
                    CellImage out{worker.cells.data(), stride,         &worker.spill,
                                  &worker.spilled,     size_.pixels(), {}};
                    const uint8_t* n = normalBytes ? normalBytes + 2 * begin : nullptr;
                    if (block.encoding == PositionEncoding::UNorm16)
                        scatterRange(block.unorm16 + 3 * begin, n, end - begin, p, out);
                    else
                        scatterRange(block.float32 + 3 * begin, n, end - begin, p, out);
                    for (int c = 0; c < 3; ++c) worker.squares[size_t(c)] += out.squares[c];
                });
    mergeWorkers();
    total_ += block.count;
}

void WeightedAccumulator::mergeWorkers() {
    std::vector<Worker*> used;
    for (auto& worker : workers_)
        if (worker->used) used.push_back(worker.get());
    const size_t channels = size_t(channels_), stride = size_t(factorStride(channels_));
    // Pixel by pixel in worker order, the same sums however the pixels are split.
    parallelFor(0, int64_t(counts_.size()), kMergeGrain, [&](int, int64_t begin, int64_t end) {
        for (Worker* worker : used) {
            float* cells = worker->cells.data();
            const double* spill = worker->spill.data();
            for (size_t i = size_t(begin); i < size_t(end); ++i) {
                float* cell = cells + stride * i;
                uint64_t count = uint64_t(cell[stride - 1]);
                if (worker->spilled) count += uint64_t(spill[stride * i + stride - 1]);
                counts_[i] += count;
                for (size_t c = 0; c < channels; ++c) {
                    double sum = cell[c];
                    if (worker->spilled) sum += spill[stride * i + c];
                    sums_[i * channels + c] += sum;
                }
                std::fill(cell, cell + stride, 0.0f);
            }
        }
    });
    for (Worker* worker : used) {
        if (worker->spilled) std::fill(worker->spill.begin(), worker->spill.end(), 0.0);
        for (size_t c = 0; c < 3; ++c) squares_[c] += worker->squares[c];
        worker->squares = {};
        worker->used = worker->spilled = false;
    }
}

std::vector<float> WeightedAccumulator::intensity() const {
    return intensityOf(sums(), total_);
}

void WeightedAccumulator::reset() {
    std::fill(counts_.begin(), counts_.end(), 0u);
    std::fill(sums_.begin(), sums_.end(), 0.0);
    squares_ = {};
    total_ = 0;
}

double estimatedRmsGray(const WeightedAccumulator& acc, double brightness, int levels) {
    const double scale = grayScale(acc.size(), brightness, levels);
    if (acc.total() == 0) return std::numeric_limits<double>::infinity();
    const double m = static_cast<double>(acc.total());
    const size_t channels = size_t(acc.channels());
    const auto sums = acc.sums();
    double variance = 0.0;
    for (size_t c = 0; c < channels; ++c) {
        double squaredMeans = 0.0;
        for (size_t i = c; i < sums.size(); i += channels)
            squaredMeans += (sums[i] / m) * (sums[i] / m);
        variance += std::max(0.0, acc.sumOfSquares(int(c)) / m - squaredMeans) / m;
    }
    return std::sqrt(variance / double(sums.size())) * scale;
}

std::vector<uint8_t> quantize(const WeightedAccumulator& acc, double brightness, int levels) {
    const std::vector<float> intensity = acc.intensity();
    const size_t channels = size_t(acc.channels()), pixels = intensity.size() / channels;
    std::vector<uint8_t> out(intensity.size());
    std::vector<float> plane(pixels);
    for (size_t c = 0; c < channels; ++c) {
        for (size_t i = 0; i < pixels; ++i) plane[i] = intensity[i * channels + c];
        const std::vector<uint8_t> q = quantize(plane, acc.size(), brightness, levels);
        for (size_t i = 0; i < pixels; ++i) out[i * channels + c] = q[i];
    }
    return out;
}

}  // namespace mcvr
