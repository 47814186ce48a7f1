#pragma once
// Views and error measures the reference-integrator tests share.

#include <vector>

#include "core/image/image_metrics.h"
#include "core/render/camera.h"

namespace mcvr::test {

/// An orthographic camera at azimuth `az`, elevation `el` and `zoom`.
inline Camera orbitCamera(const VolumeInfo& info, double az, double el, ImageSize size,
                          double zoom = 1) {
    ViewParams view;
    view.azimuthDeg = az;
    view.elevationDeg = el;
    view.zoom = zoom;
    return Camera(info, view, size);
}

/// RMS difference in gray levels of Eq. 15 between two double images.
inline double rmsGray(const std::vector<double>& image, const std::vector<double>& reference,
                      ImageSize size) {
    const std::vector<float> f(image.begin(), image.end());
    return rmsDifferenceGray(f, reference, size);
}

}  // namespace mcvr::test
