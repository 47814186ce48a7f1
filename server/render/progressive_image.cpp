#include "server/render/progressive_image.h"

#include <algorithm>

#include "core/render/image_io.h"
#include "core/render/image_quantization.h"
#include "core/shading/normal_pass.h"
#include "core/util/error.h"

namespace mcvr::http {

ProgressiveImage::ProgressiveImage(std::shared_ptr<const PointCloud> cloud,
                                   const RenderParams& params)
    : cloud_(std::move(cloud)),
      params_(params),
      camera_(cloud_->header().volume, params.view, params.size),
      scene_(params.scene()) {
    if (params_.mode == RenderMode::XRay) {
        counts_.emplace(params_.size);
        return;
    }
    if (params_.mode == RenderMode::Shaded) {
        const auto index = cloud_->findAttribute(kNormalAttribute);
        if (!index) throw Error("internal error: the shaded image's cloud has no normals");
        normals_ = cloud_->attribute(*index);
        table_.emplace(scene_);
    }
    weights_.emplace(params_.size, renderModeChannels(params_.mode));
}

uint64_t ProgressiveImage::samples() const {
    return counts_ ? counts_->total() : weights_->total();
}

void ProgressiveImage::advance(uint64_t end) {
    const uint64_t first = samples();
    end = std::min(end, cloud_->size());
    if (end <= first) return;
    const PositionBlock block = cloud_->positions().subblock(first, end - first);
    if (counts_) return counts_->add(cloud_->header(), block, camera_);
    const auto normals =
        normals_.empty() ? normals_ : normals_.subspan(2 * first, 2 * (end - first));
    weights_->add(cloud_->header(), block, normals, camera_,
                  {table_ ? &*table_ : nullptr, scene_.depthCue});
}

RenderedImage ProgressiveImage::encode() const {
    const double b = params_.displayBrightness();
    const int channels = renderModeChannels(params_.mode);
    RenderedImage image;
    image.mediaType = formatMediaType(params_.format);
    if (counts_) {
        image.samples = counts_->total();
        image.estimatedRms = estimatedRmsGray(*counts_, b);
        image.bytes = params_.format == ImageFormat::Exr
                          ? encodeImageFloat("exr", counts_->intensity(), params_.size)
                          : encodeImage8(formatExtension(params_.format), quantize(*counts_, b),
                                         params_.size);
        return image;
    }
    image.samples = weights_->total();
    image.estimatedRms = estimatedRmsGray(*weights_, b);
    image.bytes = params_.format == ImageFormat::Exr
                      ? encodeImageFloat("exr", weights_->intensity(), params_.size, channels)
                      : encodeImage8(formatExtension(params_.format), quantize(*weights_, b),
                                     params_.size, channels);
    return image;
}

}  // namespace mcvr::http
