#include "core/reference/axis_projection.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "core/util/error.h"

namespace mcvr {

namespace {

/// A camera direction that lies along world axis `axis`, pointing by `sign`.
struct SignedAxis {
    int axis;
    double sign;
};

std::optional<SignedAxis> alongAxis(const glm::dvec3& v) {
    constexpr double kTolerance = 1e-9;
    for (int a = 0; a < 3; ++a) {
        const bool others =
            std::abs(v[(a + 1) % 3]) < kTolerance && std::abs(v[(a + 2) % 3]) < kTolerance;
        if (others && std::abs(std::abs(v[a]) - 1.0) < kTolerance)
            return SignedAxis{a, v[a] > 0.0 ? 1.0 : -1.0};
    }
    return std::nullopt;
}

/// Weights w[t][i] of voxel i (along one world axis) in image column or row t:
/// the kernel's integral over the pixel's interval, H((b - x_i)/s) - H((a - x_i)/s).
/// Only [first[t], last[t]) can be non-zero.
struct PixelWeights {
    int64_t voxels = 0;
    std::vector<double> w;
    std::vector<int64_t> first, last;

    double at(int64_t t, int64_t i) const { return w[size_t(t * voxels + i)]; }
};

/// Image index t covers the camera-axis interval [start + t step, start + (t+1) step]
/// (step may be negative); the camera axis is world axis `axis` times `sign`.
PixelWeights pixelWeights(int count, double start, double step, SignedAxis camAxis,
                          const VolumeInfo& info, KernelType kernel) {
    const int64_t n = info.dims[size_t(camAxis.axis)];
    const double s = info.spacing[camAxis.axis];
    const double half = 0.5 * double(n) * s;
    PixelWeights pw;
    pw.voxels = n;
    pw.w.assign(size_t(count * n), 0.0);
    pw.first.assign(size_t(count), n);
    pw.last.assign(size_t(count), 0);
    for (int t = 0; t < count; ++t) {
        const double c0 = camAxis.sign * (start + t * step);
        const double c1 = camAxis.sign * (start + (t + 1) * step);
        const double a = std::min(c0, c1), b = std::max(c0, c1);
        for (int64_t i = 0; i < n; ++i) {
            const double x = (double(i) + 0.5) * s - half;
            const double weight =
                std::max(0.0, kernelCdf(kernel, (b - x) / s) - kernelCdf(kernel, (a - x) / s));
            pw.w[size_t(t * n + i)] = weight;
            if (weight > 0.0) {
                pw.first[size_t(t)] = std::min(pw.first[size_t(t)], i);
                pw.last[size_t(t)] = i + 1;
            }
        }
    }
    return pw;
}

/// Sum along the view axis: P[j * nRight + i] with i along the right axis and
/// j along the up axis. Also checks every sample is a density.
std::vector<double> project(const InMemoryVolume& volume, int rightAxis, int upAxis,
                            double* total) {
    const VolumeInfo& info = volume.info();
    const int64_t nRight = info.dims[size_t(rightAxis)];
    std::vector<double> p(size_t(nRight * info.dims[size_t(upAxis)]), 0.0);
    double sum = 0.0;
    int64_t c[3];
    for (c[2] = 0; c[2] < info.dims[2]; ++c[2])
        for (c[1] = 0; c[1] < info.dims[1]; ++c[1])
            for (c[0] = 0; c[0] < info.dims[0]; ++c[0]) {
                const float f = volume.at(c[0], c[1], c[2]);
                if (!(f >= 0.0f) || !std::isfinite(f))
                    throw VolumeError(
                        (info.path.empty() ? info.name : info.path) + ": sample (" +
                        std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " +
                        std::to_string(c[2]) + ") is " + std::to_string(f) +
                        "; densities must be finite and >= 0 (map or clamp them first)");
                p[size_t(c[upAxis] * nRight + c[rightAxis])] += f;
                sum += f;
            }
    *total = sum;
    return p;
}

struct AxisView {
    SignedAxis forward, right, up;
};

AxisView axisView(const Camera& camera) {
    if (camera.perspective())
        throw ArgumentError(
            "the exact axis image needs an orthographic camera; "
            "drop the perspective option");
    const auto f = alongAxis(camera.forward());
    const auto r = alongAxis(camera.right());
    const auto u = alongAxis(camera.up());
    if (!f || !r || !u)
        throw ArgumentError("the exact axis image needs a view along a volume axis: azimuth " +
                            std::to_string(camera.view().azimuthDeg) + " and elevation " +
                            std::to_string(camera.view().elevationDeg) +
                            " degrees given; use an azimuth that is a multiple of 90 with "
                            "elevation 0 or +-90");
    return {*f, *r, *u};
}

}  // namespace

std::vector<double> exactAxisImage(const InMemoryVolume& volume, KernelType kernel,
                                   const Camera& camera) {
    const AxisView view = axisView(camera);
    const VolumeInfo& info = volume.info();
    const int width = camera.size().width, height = camera.size().height;
    const double p = camera.pixelSize();

    double total = 0.0;
    const std::vector<double> proj = project(volume, view.right.axis, view.up.axis, &total);
    if (!(total > 0.0))
        throw VolumeError((info.path.empty() ? info.name : info.path) +
                          ": every sample is 0, so there is no density to render");

    // Column u spans right-coordinate [-W p/2 + u p, ...]; row v spans
    // up-coordinate [H p/2 - v p, ...] downwards.
    const PixelWeights cols = pixelWeights(width, -0.5 * width * p, p, view.right, info, kernel);
    const PixelWeights rows = pixelWeights(height, 0.5 * height * p, -p, view.up, info, kernel);
    const int64_t nRight = cols.voxels, nUp = rows.voxels;

    // Separable: T = P Wcol^T, then image = Wrow T.
    std::vector<double> t(size_t(nUp * width), 0.0);
    for (int64_t j = 0; j < nUp; ++j)
        for (int u = 0; u < width; ++u) {
            double sum = 0.0;
            for (int64_t i = cols.first[size_t(u)]; i < cols.last[size_t(u)]; ++i)
                sum += proj[size_t(j * nRight + i)] * cols.at(u, i);
            t[size_t(j * width + u)] = sum;
        }
    std::vector<double> image(size_t(width) * size_t(height), 0.0);
    for (int v = 0; v < height; ++v)
        for (int64_t j = rows.first[size_t(v)]; j < rows.last[size_t(v)]; ++j) {
            const double wr = rows.at(v, j) / total;
            for (int u = 0; u < width; ++u)
                image[size_t(v) * size_t(width) + size_t(u)] += wr * t[size_t(j * width + u)];
        }
    return image;
}

}  // namespace mcvr
