#include "core/cloud/point_cloud.h"

namespace mcvr {

PointCloud::PointCloud(CloudHeader header) : header_(std::move(header)) {
    invExtent_ = 1.0 / (header_.frame.hi - header_.frame.lo);
    const size_t n = static_cast<size_t>(3 * header_.sampleCount);
    if (header_.positions == PositionEncoding::UNorm16)
        unorm16_.resize(n);
    else
        float32_.resize(n);
}

PositionBlock PointCloud::positions() const {
    PositionBlock b;
    b.encoding = header_.positions;
    b.unorm16 = unorm16_.empty() ? nullptr : unorm16_.data();
    b.float32 = float32_.empty() ? nullptr : float32_.data();
    b.count = header_.sampleCount;
    return b;
}

int PointCloud::bytesPerSample() const {
    return header_.positions == PositionEncoding::UNorm16 ? 6 : 12;
}

}  // namespace mcvr
