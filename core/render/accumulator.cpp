#include "core/render/accumulator.h"

#include <algorithm>
#include <cassert>
#include <numeric>
#include <string>

#include "core/image/image_quantization.h"
#include "core/render/pixel_indices.h"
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

/// Pixels below which a merge of worker images stays on one thread.
constexpr int64_t kMergeGrain = int64_t(1) << 17;

/// Rows of at least this many pixels lie a multiple of 4 KiB apart or
/// close to it, where the same column of nearby rows shares cache sets
/// and the processor takes an increment's load for one that must wait on
/// the store before it. Samples in curve order (set-coded chunks) hit
/// nearby rows one after the other, so their worker images pad such rows.
constexpr int kPaddedWidth = 1024;

/// The row stride of worker images for samples in curve order.
int curveOrderStride(ImageSize size) {
    return size.width >= kPaddedWidth ? size.width + 16 : size.width;
}

/// Projects and counts samples [begin, end) of `block`, a block of pixel
/// indices at a time, into a worker image (the indexer's stride and one
/// slot more, for the samples outside the image).
void countBlock(const PositionBlock& block, int64_t begin, int64_t end, const PixelIndexer& indexer,
                uint32_t* counts) {
    uint32_t index[kPixelBlock];
    for (int64_t first = begin; first < end; first += kPixelBlock) {
        const int n = int(std::min<int64_t>(kPixelBlock, end - first));
        if (block.encoding == PositionEncoding::UNorm16)
            indexer.project(block.unorm16 + 3 * first, n, index);
        else
            indexer.project(block.float32 + 3 * first, n, index);
        for (int k = 0; k < n; ++k) ++counts[index[k]];
    }
}

/// Adds a worker's row into the image's, saturating at kMaxCount unless
/// `plain`; returns whether a sum saturated.
bool mergeRow(uint32_t* c, uint32_t* s, int64_t n, bool plain) {
    if (plain) {
        for (int64_t i = 0; i < n; ++i) c[i] += s[i];
        std::fill(s, s + n, 0u);
        return false;
    }
    bool wrappedAny = false;
    for (int64_t i = 0; i < n; ++i) {
        const uint32_t sum = c[i] + s[i];
        const bool wrapped = sum < c[i];
        wrappedAny |= wrapped;
        c[i] = wrapped ? Accumulator::kMaxCount : sum;
    }
    std::fill(s, s + n, 0u);
    return wrappedAny;
}

}  // namespace

Accumulator::Accumulator(ImageSize size) : size_(size) {
    if (size.width < 1 || size.height < 1 || size.width > kMaxImageSide ||
        size.height > kMaxImageSide)
        throw ArgumentError("image size " + toString(size) + ": each side must be from 1 to " +
                            std::to_string(kMaxImageSide) + " pixels");
    counts_.assign(static_cast<size_t>(size.pixels()) + 1, 0);
}

Accumulator Accumulator::fromCounts(ImageSize size, std::vector<uint32_t> counts, uint64_t total) {
    Accumulator acc(size);
    if (counts.size() != acc.counts().size())
        throw ArgumentError("saved counts hold " + std::to_string(counts.size()) +
                            " pixels but a " + toString(size) + " image needs " +
                            std::to_string(acc.counts().size()));
    const uint64_t sum = std::accumulate(counts.begin(), counts.end(), uint64_t(0));
    if (sum > total)
        throw ArgumentError("saved counts sum to " + std::to_string(sum) +
                            " samples but the saved total is " + std::to_string(total) +
                            ": the counts and the total do not belong together");
    acc.overflowed_ = std::find(counts.begin(), counts.end(), kMaxCount) != counts.end();
    acc.counts_ = std::move(counts);
    acc.counts_.push_back(0);
    acc.total_ = total;
    return acc;
}

void Accumulator::add(const CloudHeader& header, const PositionBlock& block, const Camera& camera) {
    if (camera.size() != size_)
        throw ArgumentError("camera renders " + toString(camera.size()) +
                            " pixels but the accumulator holds a " + toString(size_) + " image");
    checkPositionBlock(block);
    // A worker's own count image cannot wrap within a piece of < 2^32 samples.
    for (uint64_t first = 0; first < block.count; first += kMaxCount) {
        const uint64_t n = std::min<uint64_t>(kMaxCount, block.count - first);
        addPiece(header, block.subblock(first, n), camera);
    }
}

void Accumulator::addPiece(const CloudHeader& header, const PositionBlock& block,
                           const Camera& camera) {
    const PixelIndexer indexer(PixelMap::forPositions(header, block.encoding, camera), size_);
    // While M stays below 2^32 no pixel can reach kMaxCount: worker 0 counts
    // straight into counts_ and the merge adds plainly.
    const bool direct = total_ + block.count <= kMaxCount;
    used_.assign(static_cast<size_t>(workerCount()), 0);
    if (scratch_.size() < used_.size()) scratch_.resize(used_.size());
    parallelFor(0, static_cast<int64_t>(block.count), parallelGrain(size_),
                [&](int worker, int64_t begin, int64_t end) {
                    uint32_t* counts = workerCounts(worker, direct, size_.width);
                    countBlock(block, begin, end, indexer, counts);
                });
    mergeWorkers(direct, size_.width);
    total_ += block.count;
}

void Accumulator::addChunks(const ChunkDecoder& decoder, std::span<const ChunkBytes> chunks,
                            const Camera& camera) {
    if (camera.size() != size_)
        throw ArgumentError("camera renders " + toString(camera.size()) +
                            " pixels but the accumulator holds a " + toString(size_) + " image");
    const CloudHeader& header = decoder.header();
    const PixelIndexer indexer(PixelMap::forPositions(header, header.positions, camera), size_,
                               curveOrderStride(size_));
    // A worker's own count image cannot wrap within a group of < 2^32 samples.
    const size_t group =
        std::max<size_t>(1, kMaxCount / std::max<uint32_t>(header.chunkSamples, 1));
    for (size_t first = 0; first < chunks.size(); first += group)
        addChunkGroup(decoder, chunks.subspan(first, std::min(group, chunks.size() - first)),
                      indexer);
}

void Accumulator::addChunkGroup(const ChunkDecoder& decoder, std::span<const ChunkBytes> chunks,
                                const PixelIndexer& indexer) {
    // Every worker counts into its own image, merged only once all its
    // chunks decoded, so that a bad chunk leaves counts_ untouched. Chunks
    // differ in size and decode on cores that may be busy with other work:
    // a worker that is done takes over chunks of the other (counts add the
    // same whoever adds them).
    used_.assign(static_cast<size_t>(workerCount()), 0);
    if (scratch_.size() < used_.size()) scratch_.resize(used_.size());
    std::vector<uint64_t> added(used_.size(), 0);
    try {
        parallelForBalanced(0, int64_t(chunks.size()), 1,
                            [&](int worker, int64_t begin, int64_t end) {
                                uint32_t* counts = workerCounts(worker, false, indexer.stride());
                                uint64_t samples = 0;
                                // Plain chunks come whole; set-coded ones in batches.
                                const auto project = [&](const PositionBlock& block) {
                                    countBlock(block, 0, int64_t(block.count), indexer, counts);
                                    samples += block.count;
                                };
                                for (int64_t c = begin; c < end; ++c)
                                    decoder.visitPositions(chunks[size_t(c)].bytes,
                                                           chunks[size_t(c)].index, project);
                                added[size_t(worker)] += samples;
                            });
    } catch (...) {
        discardWorkers();
        throw;
    }
    const uint64_t samples = std::accumulate(added.begin(), added.end(), uint64_t(0));
    mergeWorkers(total_ + samples <= kMaxCount, indexer.stride());
    total_ += samples;
}

uint32_t* Accumulator::workerCounts(int worker, bool direct, int stride) {
    // Called concurrently, each worker touching only its own slots.
    const size_t w = static_cast<size_t>(worker);
    assert(w < used_.size());
    if (direct && w == 0) return counts_.data();
    used_[w] = 1;
    const size_t slots = size_t(stride) * size_t(size_.height) + 1;
    if (scratch_[w].size() != slots) scratch_[w].assign(slots, 0);
    return scratch_[w].data();
}

void Accumulator::mergeWorkers(bool direct, int rowStride) {
    std::vector<uint32_t*> parts;
    for (size_t w = 0; w < used_.size(); ++w)
        if (used_[w]) parts.push_back(scratch_[w].data());
    if (parts.empty()) return;
    std::vector<char> saturated(size_t(workerCount()), 0);
    const int64_t width = size_.width, stride = rowStride;
    // Every pixel's sum, and the parts back to zero, split over the workers
    // by rows.
    parallelFor(0, size_.height, std::max<int64_t>(1, kMergeGrain / width),
                [&](int worker, int64_t begin, int64_t end) {
                    for (uint32_t* s : parts)
                        for (int64_t y = begin; y < end; ++y)
                            saturated[size_t(worker)] |=
                                mergeRow(counts_.data() + y * width, s + y * stride, width, direct);
                });
    for (uint32_t* s : parts) s[stride * size_.height] = 0;
    overflowed_ |= std::find(saturated.begin(), saturated.end(), 1) != saturated.end();
}

void Accumulator::discardWorkers() {
    for (size_t w = 0; w < used_.size(); ++w)
        if (used_[w]) std::fill(scratch_[w].begin(), scratch_[w].end(), 0u);
}

std::vector<float> Accumulator::intensity() const {
    return intensityOf(counts(), total_);
}

void Accumulator::reset() {
    std::fill(counts_.begin(), counts_.end(), 0u);
    total_ = 0;
    overflowed_ = false;
}

}  // namespace mcvr
