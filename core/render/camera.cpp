#include "core/render/camera.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "core/util/error.h"
#include "core/volume_io/patient_axes.h"

namespace mcvr {

namespace {

/// sin and cos of an angle in degrees, exact at multiples of 90 so that axis
/// views put world axes exactly on image axes.
glm::dvec2 sinCosDeg(double deg) {
    const double quarter = deg / 90.0;
    if (quarter == std::floor(quarter) && std::abs(quarter) < 1e15) {
        static constexpr double kSin[4] = {0.0, 1.0, 0.0, -1.0};
        const int q = static_cast<int>(std::fmod(quarter, 4.0) + 4.0) % 4;
        return {kSin[q], kSin[(q + 1) % 4]};
    }
    const double rad = deg * std::numbers::pi / 180.0;
    return {std::sin(rad), std::cos(rad)};
}

}  // namespace

Camera::Camera(const VolumeInfo& volume, ViewParams view, ImageSize size)
    : view_(view), size_(size), baseRadius_(volume.boundingRadius()) {
    checkView(view_, size_);
    if (!(baseRadius_ > 0.0))
        throw ArgumentError("volume '" + volume.name + "' has an empty box (dims or spacing 0)");
    const glm::dvec2 az = sinCosDeg(view_.azimuthDeg);
    const glm::dvec2 el = sinCosDeg(view_.elevationDeg);
    forward_ = {az.x * el.y, -el.x, az.y * el.y};
    right_ = {az.y, 0.0, -az.x};
    up_ = glm::cross(forward_, right_);
    // Samples sit in the index-aligned frame; the view is given in the
    // patient's: the camera's frame, not every sample, is turned by the
    // volume's axes. Exact for axis-aligned axes, whose products are 0 or +-1.
    if (!isIndexAligned(volume.axes)) {
        const glm::dmat3 toIndex = glm::transpose(volume.axes);
        forward_ = toIndex * forward_;
        right_ = toIndex * right_;
        up_ = toIndex * up_;
    }
    pixelSize_ = 2.0 * radius() / std::min(size_.width, size_.height);
    tanHalfFov_ = std::tan(view_.fovDeg * std::numbers::pi / 360.0) / view_.zoom;
    // The pan in pixels: R0 / p each way orthographic; tan(fov / 2) k with
    // k = H / (2 tanHalfFov) in perspective, i.e. H zoom / 2.
    const double unit =
        view_.perspective ? 0.5 * size_.height * view_.zoom : baseRadius_ / pixelSize_;
    center_ = {0.5 * size_.width - view_.panX * unit, 0.5 * size_.height + view_.panY * unit};
}

glm::dvec2 Camera::project(const glm::dvec3& world, double* depth) const {
    const glm::dvec3 d = world - eye();
    const double z = glm::dot(d, forward_);
    if (depth) *depth = z;
    if (!view_.perspective) {
        return {glm::dot(world, right_) / pixelSize_ + center_.x,
                center_.y - glm::dot(world, up_) / pixelSize_};
    }
    if (!(z > nearDistance())) {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        return {nan, nan};
    }
    const double scale = 0.5 * size_.height / (z * tanHalfFov_);
    return {center_.x + glm::dot(d, right_) * scale, center_.y - glm::dot(d, up_) * scale};
}

}  // namespace mcvr
