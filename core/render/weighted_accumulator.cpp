#include "core/render/weighted_accumulator.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "core/render/pixel_map.h"
#include "core/shading/normal_encoding.h"
#include "core/shading/shading_table.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

/// A pixel of a worker's partial image: float sums of the current runs and
/// the worker's count, in 16 bytes so that a sample touches one cache line.
struct Cell {
    float sum[3];
    uint32_t count;
};
static_assert(sizeof(Cell) == 16);

/// Blocks below this stay on one thread: merging a worker's image costs a
/// pass over all pixels, which must stay small next to its samples.
int64_t parallelGrain(ImageSize size) {
    return std::max<int64_t>(int64_t(1) << 16, 2 * size.pixels());
}

/// t = dot(world, forward) / R as an affine function of stored coordinates.
std::array<double, 4> depthRow(const CloudHeader& header, PositionEncoding encoding,
                               const Camera& camera) {
    const VolumeInfo& v = header.volume;
    const bool unorm = encoding == PositionEncoding::UNorm16;
    const glm::dvec3 lo = unorm ? header.frame.lo : glm::dvec3(0.0);
    const glm::dvec3 step = unorm ? (header.frame.hi - header.frame.lo) / 65535.0 : glm::dvec3(1.0);
    const glm::dvec3 f = camera.forward() / camera.radius();
    const glm::dvec3 g = step * v.spacing * f;
    return {g.x, g.y, g.z, glm::dot(v.indexToWorld(lo), f)};
}

/// Everything the inner loop reads besides the samples.
struct ScatterParams {
    PixelMap map;
    std::array<double, 4> depth;
    double strength;
    const float* table;  // 3 floats per normal code, when shading
    ImageSize size;
};

/// Where a worker's partial sums go.
struct WorkerImage {
    Cell* cells;
    std::vector<double>* spill;
    bool* spilled;
    double squares[3];
};

/// A full run of a pixel moves into the worker's double totals: no float
/// partial sum ever holds more than kFloatRun samples of one pixel.
void spillRun(WorkerImage& out, int64_t pixel, ImageSize size) {
    std::vector<double>& spill = *out.spill;
    if (spill.empty()) spill.assign(static_cast<size_t>(size.pixels()) * 3, 0.0);
    *out.spilled = true;
    Cell& cell = out.cells[pixel];
    for (int c = 0; c < 3; ++c) {
        spill[size_t(3 * pixel + c)] += cell.sum[c];
        cell.sum[c] = 0.0f;
    }
}

/// The inner loop: the projection of accumulator.cpp, then the weight (a
/// table look-up of s by normal code, times d from one more affine row) and
/// a float add per channel.
template <int Channels, DepthCueKind Cue, bool Perspective, typename Stored>
void scatter(const Stored* q, const uint8_t* normals, int64_t n, const ScatterParams& p,
             WorkerImage& out) {
    const auto& m = p.map.m;
    const double m0 = m[0], m1 = m[1], m2 = m[2], m3 = m[3];
    const double m4 = m[4], m5 = m[5], m6 = m[6], m7 = m[7];
    const double m8 = m[8], m9 = m[9], m10 = m[10], m11 = m[11];
    const double t0 = p.depth[0], t1 = p.depth[1], t2 = p.depth[2], t3 = p.depth[3];
    const double nearDepth = p.map.nearDepth, strength = p.strength;
    const double w = p.size.width, h = p.size.height;
    const int64_t stride = p.size.width;
    double sq0 = 0.0, sq1 = 0.0, sq2 = 0.0;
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
        if (!(x >= 0.0 && x < w && y >= 0.0 && y < h)) continue;
        float d = 1.0f;
        if constexpr (Cue == DepthCueKind::Linear) {
            const double t = t0 * a + t1 * b + t2 * c + t3;
            d = static_cast<float>(std::clamp(0.5 * (1.0 - t), 0.0, 1.0));
        } else if constexpr (Cue == DepthCueKind::Exponential) {
            const double t = t0 * a + t1 * b + t2 * c + t3;
            d = std::exp(static_cast<float>(-strength * (t + 1.0)));
        }
        const int64_t pixel = static_cast<int64_t>(y) * stride + static_cast<int64_t>(x);
        Cell& cell = out.cells[pixel];
        if constexpr (Channels == 3) {
            const float* s = p.table + 3 * size_t(loadOct16(normals + 2 * k));
            const float w0 = s[0] * d, w1 = s[1] * d, w2 = s[2] * d;
            cell.sum[0] += w0;
            cell.sum[1] += w1;
            cell.sum[2] += w2;
            sq0 += double(w0 * w0);
            sq1 += double(w1 * w1);
            sq2 += double(w2 * w2);
        } else {
            cell.sum[0] += d;
            sq0 += double(d * d);
        }
        if ((++cell.count & (WeightedAccumulator::kFloatRun - 1)) == 0)
            spillRun(out, pixel, p.size);
    }
    out.squares[0] += sq0;
    out.squares[1] += sq1;
    out.squares[2] += sq2;
}

template <int Channels, DepthCueKind Cue>
void scatterEncoded(const PositionBlock& block, const uint8_t* normals, int64_t begin, int64_t end,
                    const ScatterParams& p, WorkerImage& out) {
    const int64_t n = end - begin;
    const uint8_t* nb = normals ? normals + 2 * begin : nullptr;
    const bool persp = p.map.perspective;
    if (block.encoding == PositionEncoding::UNorm16) {
        const uint16_t* q = block.unorm16 + 3 * begin;
        persp ? scatter<Channels, Cue, true>(q, nb, n, p, out)
              : scatter<Channels, Cue, false>(q, nb, n, p, out);
    } else {
        const float* q = block.float32 + 3 * begin;
        persp ? scatter<Channels, Cue, true>(q, nb, n, p, out)
              : scatter<Channels, Cue, false>(q, nb, n, p, out);
    }
}

template <int Channels>
void scatterRange(const PositionBlock& block, const uint8_t* normals, int64_t begin, int64_t end,
                  DepthCueKind cue, const ScatterParams& p, WorkerImage& out) {
    switch (cue) {
        case DepthCueKind::Off:
            return scatterEncoded<Channels, DepthCueKind::Off>(block, normals, begin, end, p, out);
        case DepthCueKind::Linear:
            return scatterEncoded<Channels, DepthCueKind::Linear>(block, normals, begin, end, p,
                                                                  out);
        case DepthCueKind::Exponential:
            return scatterEncoded<Channels, DepthCueKind::Exponential>(block, normals, begin, end,
                                                                       p, out);
    }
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
    if (block.count == 0) return;
    const bool unorm = block.encoding == PositionEncoding::UNorm16;
    if ((unorm ? static_cast<const void*>(block.unorm16) : block.float32) == nullptr)
        throw ArgumentError("position block of " + std::to_string(block.count) + " " +
                            encodingName(block.encoding) +
                            " samples has no data for that encoding");
    if (channels == 3 && normals.size() < 2 * block.count)
        throw ArgumentError("shading " + std::to_string(block.count) + " samples needs " +
                            std::to_string(2 * block.count) + " bytes of normals, got " +
                            std::to_string(normals.size()));
}

}  // namespace

struct WeightedAccumulator::Worker {
    std::vector<Cell> cells;    // zero between calls
    std::vector<double> spill;  // W*H*3 totals of full runs, allocated on first need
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
    ScatterParams p{PixelMap::forPositions(header, block.encoding, camera),
                    depthRow(header, block.encoding, camera), weighting.depthCue.strength,
                    weighting.shading ? weighting.shading->data() : nullptr, size_};
    const uint8_t* normalBytes = channels_ == 3 ? normals.data() : nullptr;
    while (workers_.size() < size_t(workerCount())) workers_.push_back(std::make_unique<Worker>());
    parallelFor(
        0, static_cast<int64_t>(block.count), parallelGrain(size_),
        [&](int w, int64_t begin, int64_t end) {
            Worker& worker = *workers_[size_t(w)];
            if (worker.cells.empty()) worker.cells.assign(counts_.size(), Cell{});
            worker.used = true;
            WorkerImage out{worker.cells.data(), &worker.spill, &worker.spilled, {}};
            if (channels_ == 3)
                scatterRange<3>(block, normalBytes, begin, end, weighting.depthCue.kind, p, out);
            else
                scatterRange<1>(block, normalBytes, begin, end, weighting.depthCue.kind, p, out);
            for (int c = 0; c < 3; ++c) worker.squares[size_t(c)] += out.squares[c];
        });
    mergeWorkers();
    total_ += block.count;
}

void WeightedAccumulator::mergeWorkers() {
    const size_t pixels = counts_.size(), channels = size_t(channels_);
    for (auto& worker : workers_) {
        if (!worker->used) continue;
        for (size_t i = 0; i < pixels; ++i) {
            Cell& cell = worker->cells[i];
            counts_[i] += cell.count;
            for (size_t c = 0; c < channels; ++c) {
                double sum = cell.sum[c];
                if (worker->spilled) sum += worker->spill[3 * i + c];
                sums_[i * channels + c] += sum;
            }
            cell = Cell{};
        }
        if (worker->spilled) std::fill(worker->spill.begin(), worker->spill.end(), 0.0);
        for (size_t c = 0; c < 3; ++c) squares_[c] += worker->squares[c];
        worker->squares = {};
        worker->used = worker->spilled = false;
    }
}

std::vector<float> WeightedAccumulator::intensity() const {
    std::vector<float> out(sums_.size(), 0.0f);
    if (total_ == 0) return out;
    const double m = static_cast<double>(total_);
    for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(sums_[i] / m);
    return out;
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
