#include "client/progressive_view.h"

#include "core/cloud/cloud_reader.h"
#include "core/image/image_io.h"
#include "core/render/coarse_projection.h"
#include "core/shading/normal_pass.h"
#include "core/util/error.h"

namespace mcvr::client {

namespace {

// The cloud of a view before the stream names one: no samples, and the
// normals a shaded view asks for, so that every mode starts with an empty
// image.
CloudHeader noCloudYet() {
    CloudHeader h;
    h.sampleCount = 0;
    h.attributes = {kNormalAttribute};
    return h;
}

}  // namespace

ProgressiveView::ProgressiveView(const ViewSettings& settings)
    : settings_(settings), frames_(settings.outDir), film_(noCloudYet(), settings.film()) {}

ProgressiveView::~ProgressiveView() = default;

void ProgressiveView::setCloud(const CloudHeader& header) {
    if (cloud_) {
        if (cloud_->contentHash() != header.contentHash())
            throw ArgumentError("the server now streams cloud " + header.contentHash() +
                                " where the view holds samples of " + cloud_->contentHash());
        return;
    }
    if (header.residual && settings_.mode != RenderMode::XRay)
        throw ArgumentError("cloud " + header.contentHash() +
                            " is a residual cloud, which makes X-ray images only (its coarse "
                            "part would need the " +
                            renderModeName(settings_.mode) +
                            " weights applied exactly): ask for a plain cloud, without --residual");
    film_ = Film(header, settings_.film(), kViewNormalsRemedy);
    camera_ = std::make_unique<Camera>(header.volume, settings_.view, settings_.size);
    cloud_ = header;
    if (film_.splitInvariant()) return;
    CloudHeader empty = header;
    empty.sampleCount = 0;
    held_.emplace(std::move(empty));
}

void ProgressiveView::setCoarse(const CoarseGrid& grid) {
    if (!cloud_ || !cloud_->residual)
        throw ArgumentError("a coarse grid for a view whose cloud is not residual");
    if (residual_) return;
    residual_.emplace(*cloud_, settings_.film(), coarseProjection(grid, *cloud_, *camera_));
    frames_.write(*residual_);
}

void ProgressiveView::setPreview(const CoarseGrid& preview) {
    if (!cloud_ || !cloud_->residual)
        throw ArgumentError("a coarse preview for a view whose cloud is not residual");
    if (residual_) return;
    frames_.write(ResidualFilm(*cloud_, settings_.film(),
                               coarsePreviewProjection(preview, *cloud_, *camera_)));
}

void ProgressiveView::add(std::vector<DecodedChunk>& chunks, uint64_t firstChunk) {
    if (cloud_ && cloud_->residual) return addResidual(chunks, firstChunk);
    for (size_t i = 0; i < chunks.size(); ++i) {
        DecodedChunk& c = chunks[i];
        if (held_) {
            // In the order readCloud gives, so that the held prefix is the
            // one `render --prefix` loads.
            if (cloud_->chunkCoding == ChunkCoding::Set)
                shuffleChunk(*cloud_, firstChunk + i, c, c.count);
            appendChunk(*held_, c, c.count);
        }
        film_.add(c, *camera_);
    }
    if (!frames_.due(samples())) return;
    const std::optional<Film> image = onePass(settings_.view);
    frames_.write(image ? *image : film_);
}

void ProgressiveView::addResidual(const std::vector<DecodedChunk>& chunks, uint64_t firstChunk) {
    if (!residual_)
        throw ArgumentError("chunks of residual cloud " + cloud_->contentHash() +
                            " came before its coarse grid");
    for (size_t i = 0; i < chunks.size(); ++i) residual_->add(chunks[i], firstChunk + i, *camera_);
    if (frames_.due(samples())) frames_.write(*residual_);
}

const Accumulator& ProgressiveView::accumulator() const {
    if (residual_)
        throw ArgumentError(
            "a residual view's image is its coarse image plus signed counts; it has no X-ray "
            "counts of its own");
    if (!film_.counts())
        throw ArgumentError("a " + renderModeName(settings_.mode) +
                            " view sums weights; it has no X-ray counts");
    return *film_.counts();
}

// The image of the prefix held, in one pass; none for X-ray views, whose
// running film is that image already.
std::optional<Film> ProgressiveView::onePass(const ViewParams& view) const {
    if (!held_) return std::nullopt;
    std::optional<Film> image(std::in_place, *cloud_, settings_.film(), kViewNormalsRemedy);
    image->addSamples(*held_, 0, held_->size(), Camera(cloud_->volume, view, settings_.size));
    return image;
}

WeightedAccumulator ProgressiveView::weightedImage() const {
    return weightedImage(settings_.view);
}

WeightedAccumulator ProgressiveView::weightedImage(const ViewParams& view) const {
    std::optional<Film> image = onePass(view);
    if (!image) throw ArgumentError("an X-ray view has no weighted image");
    return std::move(*image).takeWeights();
}

void ProgressiveView::writeFinal() const {
    if (residual_) {
        ImageFileSet files;
        files.add8((settings_.outDir / "final.png").string(), residual_->pixels(), settings_.size);
        files.addFloat((settings_.outDir / "final.exr").string(), residual_->intensity(),
                       settings_.size);
        return files.commit();
    }
    const std::optional<Film> image = onePass(settings_.view);
    const Film& shown = image ? *image : film_;
    shown.writeFiles((settings_.outDir / "final.png").string(),
                     (settings_.outDir / "final.exr").string());
}

}  // namespace mcvr::client
