#include "server/render/progressive_image.h"

namespace mcvr::server {

ProgressiveImage::ProgressiveImage(std::shared_ptr<const PointCloud> cloud,
                                   const RenderParams& params)
    : cloud_(std::move(cloud)),
      params_(params),
      camera_(cloud_->header().volume, params.view, params.size),
      film_(cloud_->header(),
            {params.size, params.mode, params.scene(), params.displayBrightness()}) {}

void ProgressiveImage::advance(uint64_t end) {
    film_.addSamples(*cloud_, samples(), end, camera_);
}

RenderedImage ProgressiveImage::encode() const {
    RenderedImage image;
    image.mediaType = formatMediaType(params_.format);
    image.samples = film_.samples();
    image.estimatedRms = film_.estimatedRmsGray();
    image.bytes = film_.encode(params_.format);
    return image;
}

}  // namespace mcvr::server
