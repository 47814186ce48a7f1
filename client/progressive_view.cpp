#include "client/progressive_view.h"

#include "core/render/image_io.h"
#include "core/render/image_quantization.h"
#include "core/util/error.h"

namespace mcvr::client {

ProgressiveView::ProgressiveView(const ViewSettings& settings)
    : settings_(settings), acc_(settings.size), frames_(settings.outDir, settings.brightness) {}

void ProgressiveView::setCloud(const CloudHeader& header) {
    if (cloud_) {
        if (cloud_->contentHash() != header.contentHash())
            throw ArgumentError("the server now streams cloud " + header.contentHash() +
                                " where the view holds samples of " + cloud_->contentHash());
        return;
    }
    camera_ = std::make_unique<Camera>(header.volume, settings_.view, settings_.size);
    cloud_ = header;
}

void ProgressiveView::add(const std::vector<DecodedChunk>& chunks) {
    for (const DecodedChunk& c : chunks) acc_.add(*cloud_, c.positions(), *camera_);
    frames_.offer(acc_);
}

double ProgressiveView::estimatedRmsGray() const {
    return mcvr::estimatedRmsGray(acc_, settings_.brightness);
}

void ProgressiveView::writeFinal() const {
    writeImage8((settings_.outDir / "final.png").string(), quantize(acc_, settings_.brightness),
                acc_.size());
    writeImageFloat((settings_.outDir / "final.exr").string(), acc_.intensity(), acc_.size());
}

}  // namespace mcvr::client
