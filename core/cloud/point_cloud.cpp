#include "core/cloud/point_cloud.h"

#include "core/cloud/sample_attribute.h"

namespace mcvr {

PointCloud::PointCloud(CloudHeader header) : header_(std::move(header)) {
    invExtent_ = 1.0 / (header_.frame.hi - header_.frame.lo);
    for (const auto& name : header_.attributes) strides_.push_back(attributeBytes(name));
    attributes_.resize(strides_.size());
    const uint64_t n = header_.sampleCount;
    header_.sampleCount = 0;
    resize(n);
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
    return positionBytes(header_.positions);
}

std::optional<size_t> PointCloud::findAttribute(std::string_view name) const {
    for (size_t i = 0; i < header_.attributes.size(); ++i)
        if (header_.attributes[i] == name) return i;
    return std::nullopt;
}

void PointCloud::resize(uint64_t n) {
    const size_t count = static_cast<size_t>(n);
    if (header_.positions == PositionEncoding::UNorm16)
        unorm16_.resize(3 * count);
    else
        float32_.resize(3 * count);
    for (size_t i = 0; i < attributes_.size(); ++i)
        attributes_[i].resize(count * static_cast<size_t>(strides_[i]));
    header_.sampleCount = n;
}

void PointCloud::reserve(uint64_t n) {
    const size_t count = static_cast<size_t>(n);
    if (header_.positions == PositionEncoding::UNorm16)
        unorm16_.reserve(3 * count);
    else
        float32_.reserve(3 * count);
    for (size_t i = 0; i < attributes_.size(); ++i)
        attributes_[i].reserve(count * static_cast<size_t>(strides_[i]));
}

}  // namespace mcvr
