#include "core/render/residual_film.h"

#include <cmath>
#include <limits>

#include "core/cloud/chunk_schedule.h"
#include "core/image/image_quantization.h"
#include "core/util/error.h"

namespace mcvr {

InMemoryVolume predictedVolume(const CoarseGrid& grid, const VolumeInfo& info) {
    const int64_t n = info.sliceVoxels();
    std::vector<float> values(static_cast<size_t>(info.voxelCount()));
    for (int64_t z = 0; z < info.dims[2]; ++z)
        predictSlice(grid, z, std::span<float>(values).subspan(size_t(z * n), size_t(n)));
    return InMemoryVolume(info, std::move(values));
}

std::vector<double> coarseImage(const CoarseGrid& grid, const CloudHeader& cloud,
                                const Camera& camera, const NumericalImageOptions& options) {
    if (!cloud.residual) throw ArgumentError("cloud " + cloud.contentHash() + " is not residual");
    const ResidualFields& r = *cloud.residual;
    const InMemoryVolume h = predictedVolume(grid, cloud.volume);
    // The integrator normalizes by h's own mass, F - D+ + D-.
    const double mass = r.densityMass - r.positiveMass + r.negativeMass;
    std::vector<double> image(size_t(camera.size().width) * size_t(camera.size().height), 0.0);
    if (!(mass > 0.0)) return image;
    image = numericalImage(h, KernelType::Tent, camera, options);
    for (double& v : image) v *= mass / r.densityMass;
    return image;
}

namespace {

const CloudHeader& residualHeader(const CloudHeader& cloud, const FilmSettings& settings,
                                  size_t coarsePixels) {
    if (!cloud.residual) throw ArgumentError("cloud " + cloud.contentHash() + " is not residual");
    if (settings.mode != RenderMode::XRay)
        throw ArgumentError(
            "a residual cloud makes X-ray images only: a shaded or depth-cued "
            "image would need the coarse part weighted exactly too; render a "
            "plain cloud for " +
            renderModeName(settings.mode));
    if (coarsePixels != size_t(settings.size.width) * size_t(settings.size.height))
        throw ArgumentError("the coarse image does not have the film's size");
    return cloud;
}

}  // namespace

ResidualFilm::ResidualFilm(const CloudHeader& cloud, const FilmSettings& settings,
                           std::vector<double> coarse)
    : cloud_(residualHeader(cloud, settings, coarse.size())),
      settings_(settings),
      coarse_(std::move(coarse)),
      signs_(residualChunkSigns(cloud)),
      positive_(cloud, settings),
      negative_(cloud, settings) {}

void ResidualFilm::addSamples(const PointCloud& cloud, uint64_t first, uint64_t end,
                              const Camera& camera) {
    end = std::min(end, cloud.size());
    for (uint64_t c = chunkOfSample(cloud_, first); c < signs_.size(); ++c) {
        const uint64_t b = std::max(first, firstSampleOfChunk(cloud_, c));
        const uint64_t e = std::min(end, firstSampleOfChunk(cloud_, c + 1));
        if (b >= e) break;
        (signs_[c] > 0 ? positive_ : negative_).addSamples(cloud, b, e, camera);
    }
}

Film& ResidualFilm::filmOf(uint64_t chunk) {
    if (chunk >= signs_.size())
        throw ArgumentError("chunk " + std::to_string(chunk) + " of cloud " + cloud_.contentHash() +
                            ", which has " + std::to_string(signs_.size()) + " chunks");
    return signs_[chunk] > 0 ? positive_ : negative_;
}

void ResidualFilm::add(const DecodedChunk& chunk, uint64_t index, const Camera& camera) {
    filmOf(index).add(chunk, camera);
}

void ResidualFilm::addChunks(std::span<const ChunkBytes> chunks, const Camera& camera) {
    for (const ChunkBytes& c : chunks) filmOf(c.index).addChunks(std::span(&c, 1), camera);
}

double ResidualFilm::weight(int sign) const {
    const ResidualFields& r = *cloud_.residual;
    return (sign > 0 ? r.positiveMass : r.negativeMass) / r.densityMass;
}

std::vector<float> ResidualFilm::intensity() const {
    const std::vector<float> plus = positive_.intensity(), minus = negative_.intensity();
    const double wp = weight(1), wm = weight(-1);
    std::vector<float> out(coarse_.size());
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = static_cast<float>(coarse_[i] + wp * plus[i] - wm * minus[i]);
    return out;
}

std::vector<double> ResidualFilm::standardErrors() const {
    const std::vector<double> plus = positive_.standardErrors(), minus = negative_.standardErrors();
    const double wp = weight(1), wm = weight(-1);
    std::vector<double> out(coarse_.size());
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = std::sqrt(wp * wp * plus[i] * plus[i] + wm * wm * minus[i] * minus[i]);
    return out;
}

double ResidualFilm::estimatedRmsGray() const {
    if ((weight(1) > 0.0 && positive_.samples() == 0) ||
        (weight(-1) > 0.0 && negative_.samples() == 0))
        return std::numeric_limits<double>::infinity();
    // The mean square of standardErrors(), without a root per pixel.
    const auto variances = [](const Film& film) {
        const Accumulator& counts = *film.counts();
        return counts.total() > 0 ? binomialSum(counts) / double(counts.total()) : 0.0;
    };
    const double wp = weight(1), wm = weight(-1);
    const double sum = wp * wp * variances(positive_) + wm * wm * variances(negative_);
    return grayScale(settings_.size, settings_.brightness) *
           std::sqrt(sum / double(std::max<size_t>(coarse_.size(), 1)));
}

std::vector<uint8_t> ResidualFilm::pixels() const {
    return quantize(intensity(), settings_.size, settings_.brightness);
}

}  // namespace mcvr
