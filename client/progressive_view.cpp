#include "client/progressive_view.h"

#include "core/cloud/cloud_reader.h"
#include "core/render/image_io.h"
#include "core/render/image_quantization.h"
#include "core/shading/normal_pass.h"
#include "core/shading/weighted_image.h"
#include "core/util/error.h"

namespace mcvr::client {

ProgressiveView::ProgressiveView(const ViewSettings& settings)
    : settings_(settings),
      acc_(settings.mode == RenderMode::XRay ? settings.size : ImageSize{1, 1}),
      frames_(settings.outDir, settings.brightness) {}

ProgressiveView::~ProgressiveView() = default;

void ProgressiveView::setCloud(const CloudHeader& header) {
    if (cloud_) {
        if (cloud_->contentHash() != header.contentHash())
            throw ArgumentError("the server now streams cloud " + header.contentHash() +
                                " where the view holds samples of " + cloud_->contentHash());
        return;
    }
    camera_ = std::make_unique<Camera>(header.volume, settings_.view, settings_.size);
    cloud_ = header;
    if (!weighted()) return;
    CloudHeader empty = header;
    empty.sampleCount = 0;
    held_.emplace(std::move(empty));
    running_.emplace(settings_.size, channels());
    if (settings_.mode != RenderMode::Shaded) return;
    normalIndex_ = held_->findAttribute(kNormalAttribute);
    if (!normalIndex_)
        throw ArgumentError("cloud " + header.contentHash() +
                            " has no normals, which a shaded view needs: ask the server for "
                            "the cloud with normals");
    table_ = std::make_unique<ShadingTable>(settings_.scene);
}

SampleWeighting ProgressiveView::weighting() const {
    return {table_.get(), settings_.scene.depthCue};
}

void ProgressiveView::add(std::vector<DecodedChunk>& chunks, uint64_t firstChunk) {
    if (!weighted()) {
        for (const DecodedChunk& c : chunks) acc_.add(*cloud_, c.positions(), *camera_);
        frames_.offer(acc_);
        return;
    }
    for (size_t i = 0; i < chunks.size(); ++i) {
        DecodedChunk& c = chunks[i];
        // In the order readCloud gives, so that the held prefix is the one
        // `render --prefix` loads.
        if (cloud_->chunkCoding == ChunkCoding::Set)
            shuffleChunk(*cloud_, firstChunk + i, c, c.count);
        const std::span<const uint8_t> normals =
            normalIndex_ ? std::span<const uint8_t>(c.attributes[*normalIndex_])
                         : std::span<const uint8_t>();
        running_->add(*cloud_, c.positions(), normals, *camera_, weighting());
        appendChunk(*held_, c, c.count);
    }
    if (frames_.due(samples())) frames_.write(weightedImage());
}

WeightedAccumulator ProgressiveView::weightedImage() const {
    return weightedImage(settings_.view);
}

WeightedAccumulator ProgressiveView::weightedImage(const ViewParams& view) const {
    if (!held_) throw ArgumentError("an X-ray view has no weighted image");
    const Camera camera(cloud_->volume, view, settings_.size);
    return mcvr::weightedImage(*held_, held_->size(), camera, settings_.mode, settings_.scene);
}

uint64_t ProgressiveView::samples() const {
    return running_ ? running_->total() : acc_.total();
}

double ProgressiveView::estimatedRmsGray() const {
    if (running_) return mcvr::estimatedRmsGray(*running_, settings_.brightness);
    return mcvr::estimatedRmsGray(acc_, settings_.brightness);
}

WeightedAccumulator ProgressiveView::finalWeighted() const {
    return held_ ? weightedImage() : WeightedAccumulator(settings_.size, channels());
}

void ProgressiveView::writeFinal() const {
    const std::string png = (settings_.outDir / "final.png").string();
    const std::string exr = (settings_.outDir / "final.exr").string();
    if (!weighted()) {
        writeImage8(png, quantize(acc_, settings_.brightness), acc_.size());
        writeImageFloat(exr, acc_.intensity(), acc_.size());
        return;
    }
    const WeightedAccumulator image = finalWeighted();
    writeImage8(png, quantize(image, settings_.brightness), settings_.size, channels());
    writeImageFloat(exr, image.intensity(), settings_.size, channels());
}

}  // namespace mcvr::client
