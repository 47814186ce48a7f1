#include "core/cloud/point_cloud.h"

#include <algorithm>

#include "core/cloud/sample_attribute.h"
#include "core/util/error.h"

namespace mcvr {

PointCloud::PointCloud(CloudHeader header) : PointCloud(std::move(header), Unwritten{}) {
    std::fill(unorm16_.begin(), unorm16_.end(), uint16_t(0));
    std::fill(float32_.begin(), float32_.end(), 0.0f);
}

PointCloud::PointCloud(CloudHeader header, Unwritten) : header_(std::move(header)) {
    invExtent_ = 1.0 / (header_.frame.hi - header_.frame.lo);
    for (const auto& name : header_.attributes) strides_.push_back(attributeBytes(name));
    attributes_.resize(strides_.size());
    const uint64_t n = header_.sampleCount;
    header_.sampleCount = 0;
    resizePositions(static_cast<size_t>(n), false);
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

size_t PointCloud::addAttribute(const std::string& name) {
    if (findAttribute(name))
        throw CloudError("the cloud already has the sample attribute '" + name + "'");
    const int stride = attributeBytes(name);
    header_.attributes.push_back(name);
    strides_.push_back(stride);
    attributes_.emplace_back(static_cast<size_t>(header_.sampleCount) * size_t(stride), 0);
    return attributes_.size() - 1;
}

void PointCloud::resizePositions(size_t count, bool zero) {
    const auto grow = [&](auto& v) {
        const size_t old = v.size();
        v.resize(3 * count);
        if (zero && v.size() > old) std::fill(v.begin() + std::ptrdiff_t(old), v.end(), 0);
    };
    if (header_.positions == PositionEncoding::UNorm16)
        grow(unorm16_);
    else
        grow(float32_);
}

void PointCloud::resize(uint64_t n) {
    const size_t count = static_cast<size_t>(n);
    resizePositions(count, true);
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

void checkPositionBlock(const PositionBlock& block) {
    if (block.count == 0) return;
    const bool unorm = block.encoding == PositionEncoding::UNorm16;
    if ((unorm ? static_cast<const void*>(block.unorm16) : block.float32) == nullptr)
        throw ArgumentError("position block of " + std::to_string(block.count) + " " +
                            encodingName(block.encoding) +
                            " samples has no data for that encoding");
}

}  // namespace mcvr
