#include "core/render/film.h"

#include <algorithm>
#include <cmath>

#include "core/shading/normal_pass.h"
#include "core/util/error.h"

namespace mcvr {

namespace {

std::optional<size_t> attributeIndex(const CloudHeader& cloud, std::string_view name) {
    const auto& names = cloud.attributes;
    const auto found = std::find(names.begin(), names.end(), name);
    if (found == names.end()) return std::nullopt;
    return size_t(found - names.begin());
}

[[noreturn]] void missingNormals(const CloudHeader& cloud, std::string_view remedy) {
    throw ArgumentError("cloud " + cloud.contentHash() +
                        " has no normals, which a shaded image needs: " + std::string(remedy));
}

// sqrt((S2_uv / M - I^2) / M) per pixel of one channel, S2_uv estimated
// from the channel's sum of squares as film.h says.
void weightedErrors(const WeightedAccumulator& acc, int channel, std::vector<double>& out) {
    const size_t channels = size_t(acc.channels());
    const auto counts = acc.counts();
    const auto sums = acc.sums();
    const auto sum = [&](size_t p) { return sums[p * channels + size_t(channel)]; };
    double equalWeights = 0.0, inImage = 0.0;
    for (size_t p = 0; p < counts.size(); ++p) {
        if (counts[p] == 0) continue;
        equalWeights += sum(p) * sum(p) / double(counts[p]);
        inImage += double(counts[p]);
    }
    if (!(inImage > 0.0)) return;
    const double spread = std::max(0.0, acc.sumOfSquares(channel) - equalWeights) / inImage;
    const double m = double(acc.total());
    for (size_t p = 0; p < counts.size(); ++p) {
        if (counts[p] == 0) continue;
        const double n = double(counts[p]), i = sum(p) / m;
        const double squares = sum(p) * sum(p) / n + n * spread;
        out[p * channels + size_t(channel)] = std::sqrt(std::max(0.0, (squares / m - i * i) / m));
    }
}

}  // namespace

Film::Film(const CloudHeader& cloud, const FilmSettings& settings, std::string_view normalsRemedy)
    : settings_(settings), cloud_(cloud) {
    grayScale(settings_.size, settings_.brightness);
    if (settings_.mode == RenderMode::XRay) {
        counts_.emplace(settings_.size);
        return;
    }
    if (settings_.mode == RenderMode::Shaded) {
        normals_ = attributeIndex(cloud_, kNormalAttribute);
        if (!normals_) missingNormals(cloud_, normalsRemedy);
        table_.emplace(sceneInIndexFrame(settings_.scene, cloud_.volume.axes));
    }
    weights_.emplace(settings_.size, channels());
}

Film::Film(const CloudHeader& cloud, const FilmSettings& settings, WeightedAccumulator sums)
    : Film(cloud, settings) {
    if (!weights_ || sums.size() != size() || sums.channels() != channels())
        throw ArgumentError("a " + toString(sums.size()) + " image of " +
                            std::to_string(sums.channels()) + " weighted channels cannot be a " +
                            toString(size()) + " " + renderModeName(settings_.mode) + " film");
    weights_ = std::move(sums);
}

SampleWeighting Film::weighting() const {
    return {table_ ? &*table_ : nullptr, settings_.scene.depthCue};
}

void Film::add(const PositionBlock& block, std::span<const uint8_t> normals, const Camera& camera) {
    if (counts_) return counts_->add(cloud_, block, camera);
    weights_->add(cloud_, block, normals_ ? normals : std::span<const uint8_t>(), camera,
                  weighting());
}

std::span<const uint8_t> Film::chunkNormals(const DecodedChunk& chunk, uint32_t samples) const {
    if (!normals_) return {};
    return std::span<const uint8_t>(chunk.attributes[*normals_]).first(2 * size_t(samples));
}

void Film::add(const DecodedChunk& chunk, const Camera& camera) {
    add(chunk.positions(), chunkNormals(chunk, chunk.count), camera);
}

const ChunkDecoder& Film::decoder() {
    if (!decoder_) decoder_.emplace(cloud_);
    return *decoder_;
}

void Film::addChunks(std::span<const ChunkBytes> chunks, const Camera& camera) {
    if (counts_) return counts_->addChunks(decoder(), chunks, camera);
    for (const ChunkBytes& c : chunks) {
        decoder().decode(c.bytes, c.index, decoded_);
        add(decoded_, camera);
    }
}

void Film::addChunkPrefix(const ChunkBytes& chunk, uint32_t samples, const Camera& camera) {
    decoder().decode(chunk.bytes, chunk.index, decoded_);
    if (samples > decoded_.count)
        throw ArgumentError("the first " + std::to_string(samples) + " samples of chunk " +
                            std::to_string(chunk.index) + ", which holds " +
                            std::to_string(decoded_.count));
    if (cloud_.chunkCoding == ChunkCoding::Set)
        shuffleChunk(cloud_, chunk.index, decoded_, samples);
    add(decoded_.positions().subblock(0, samples), chunkNormals(decoded_, samples), camera);
}

std::span<const uint8_t> Film::cloudNormals(const PointCloud& cloud, uint64_t first,
                                            uint64_t end) const {
    if (!normals_) return {};
    const auto index = cloud.findAttribute(kNormalAttribute);
    if (!index) missingNormals(cloud.header(), kNormalsRemedy);
    return cloud.attribute(*index).subspan(2 * first, 2 * (end - first));
}

void Film::addSamples(const PointCloud& cloud, uint64_t first, uint64_t end, const Camera& camera) {
    end = std::min(end, cloud.size());
    if (end <= first) return;
    const PositionBlock block = cloud.positions().subblock(first, end - first);
    if (counts_) return counts_->add(cloud.header(), block, camera);
    weights_->add(cloud.header(), block, cloudNormals(cloud, first, end), camera, weighting());
}

void Film::reset() {
    if (counts_) counts_->reset();
    if (weights_) weights_->reset();
}

uint64_t Film::samples() const {
    return counts_ ? counts_->total() : weights_->total();
}

std::vector<float> Film::intensity() const {
    return counts_ ? counts_->intensity() : weights_->intensity();
}

std::vector<double> Film::standardErrors() const {
    std::vector<double> out(size_t(size().pixels()) * size_t(channels()), 0.0);
    if (samples() == 0) return out;
    if (weights_) {
        for (int c = 0; c < channels(); ++c) weightedErrors(*weights_, c, out);
        return out;
    }
    const double m = double(counts_->total());
    const auto counts = counts_->counts();
    for (size_t p = 0; p < counts.size(); ++p) {
        const double i = counts[p] / m;
        out[p] = std::sqrt(i * (1.0 - i) / m);
    }
    return out;
}

double Film::estimatedRmsGray() const {
    return counts_ ? mcvr::estimatedRmsGray(*counts_, settings_.brightness)
                   : mcvr::estimatedRmsGray(*weights_, settings_.brightness);
}

std::vector<uint8_t> Film::pixels() const {
    return counts_ ? quantize(*counts_, settings_.brightness)
                   : quantize(*weights_, settings_.brightness);
}

WeightedAccumulator Film::takeWeights() && {
    if (!weights_)
        throw ArgumentError("an X-ray film counts samples: it holds no weighted sums to hand over");
    return std::move(*weights_);
}

}  // namespace mcvr
