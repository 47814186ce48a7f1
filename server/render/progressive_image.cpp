#include "server/render/progressive_image.h"

#include "core/image/image_io.h"
#include "core/render/coarse_projection.h"

namespace mcvr::server {

ProgressiveImage::ProgressiveImage(std::shared_ptr<const LoadedCloud> cloud,
                                   const RenderParams& params)
    : cloud_(std::move(cloud)),
      params_(params),
      camera_(cloud_->cloud.header().volume, params.view, params.size) {
    const CloudHeader& header = cloud_->cloud.header();
    const FilmSettings settings{params.size, params.mode, params.scene(),
                                params.displayBrightness()};
    if (!cloud_->coarse) {
        film_.emplace(header, settings);
        return;
    }
    residual_.emplace(header, settings, coarseProjection(*cloud_->coarse, header, camera_));
}

uint64_t ProgressiveImage::samples() const {
    return film_ ? film_->samples() : residual_->samples();
}

void ProgressiveImage::advance(uint64_t end) {
    if (film_)
        film_->addSamples(cloud_->cloud, samples(), end, camera_);
    else
        residual_->addSamples(cloud_->cloud, samples(), end, camera_);
}

RenderedImage ProgressiveImage::encode() const {
    RenderedImage image;
    image.mediaType = formatMediaType(params_.format);
    image.samples = samples();
    if (film_) {
        image.estimatedRms = film_->estimatedRmsGray();
        image.bytes = film_->encode(params_.format);
        return image;
    }
    image.estimatedRms = residual_->estimatedRmsGray();
    image.bytes =
        params_.format == ImageFormat::Exr
            ? encodeImageFloat("exr", residual_->intensity(), params_.size)
            : encodeImage8(formatExtension(params_.format), residual_->pixels(), params_.size);
    return image;
}

}  // namespace mcvr::server
