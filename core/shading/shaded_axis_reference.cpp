#include "core/shading/shaded_axis_reference.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>

#include "core/reference/gauss_legendre.h"
#include "core/shading/lambert_shading.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {
namespace {

/// Quadrature nodes along one volume axis, in voxel-index coordinates.
struct AxisNodes {
    std::vector<double> u, w;
};

/// Pieces over the kernel's support [-r, n - 1 + r], cut at every half
/// voxel and at every pixel edge in `edges`.
AxisNodes axisNodes(int64_t n, double r, std::vector<double> edges, const QuadratureRule& rule) {
    const double lo = -r, hi = double(n - 1) + r;
    for (double b = std::ceil(2.0 * lo) / 2.0; b <= hi; b += 0.5) edges.push_back(b);
    edges.push_back(lo);
    edges.push_back(hi);
    std::sort(edges.begin(), edges.end());
    AxisNodes nodes;
    for (size_t i = 0; i + 1 < edges.size(); ++i) {
        const double a = std::max(edges[i], lo), b = std::min(edges[i + 1], hi);
        if (!(b - a > 1e-12)) continue;
        for (size_t j = 0; j < rule.x.size(); ++j) {
            nodes.u.push_back(a + (b - a) * rule.x[j]);
            nodes.w.push_back((b - a) * rule.w[j]);
        }
    }
    return nodes;
}

int axisOf(const glm::dvec3& v) {
    for (int a = 0; a < 3; ++a)
        if (std::abs(std::abs(v[a]) - 1.0) < 1e-12) return a;
    return -1;
}

/// Pixel edges along world axis `a` in voxel-index coordinates, when the
/// image axis `dir` (right or up) lies along it: the pixel coordinate is
/// `origin + sign * dot(world, dir) / p`, an integer at each edge.
std::vector<double> pixelEdges(const VolumeInfo& info, int a, const glm::dvec3& dir, int pixels,
                               double origin, double sign, double p) {
    std::vector<double> edges;
    if (axisOf(dir) != a) return edges;
    const double half = 0.5 * double(info.dims[size_t(a)]) * info.spacing[a];
    for (int m = 0; m <= pixels; ++m) {
        const double world = (m - origin) * p / (sign * dir[a]);
        edges.push_back((world + half) / info.spacing[a] - 0.5);
    }
    return edges;
}

/// The voxels the kernel reaches from one node along one axis and their
/// kernelPdf weights, found once per node rather than once per evaluation
/// (the nodes form a tensor grid, so each axis's node recurs for every
/// node of the other two).
struct NodeTaps {
    int64_t first = 0;
    int count = 0;
    double w[5] = {};  // the B-spline's support [-2, 2] holds five voxels at an integer
};

std::vector<NodeTaps> nodeTaps(const AxisNodes& nodes, KernelType kernel, int64_t n) {
    const double r = kernelRadius(kernel);
    std::vector<NodeTaps> taps;
    for (const double u : nodes.u) {
        NodeTaps t;
        t.first = std::max<int64_t>(0, int64_t(std::ceil(u - r)));
        const int64_t last = std::min<int64_t>(n - 1, int64_t(std::floor(u + r)));
        for (int64_t i = t.first; i <= last && t.count < 5; ++i)
            t.w[t.count++] = kernelPdf(kernel, u - double(i));
        taps.push_back(t);
    }
    return taps;
}

/// f and grad f of the reconstruction at the quadrature nodes, straight from
/// the samples with kernelPdf: independent of the renderer's fast paths.
class Field {
  public:
    explicit Field(const InMemoryVolume& volume) : v_(volume) {
        const VolumeInfo& info = volume.info();
        g_.resize(size_t(info.voxelCount()));
        for (int64_t k = 0; k < info.dims[2]; ++k)
            for (int64_t j = 0; j < info.dims[1]; ++j)
                for (int64_t i = 0; i < info.dims[0]; ++i)
                    g_[index(i, j, k)] = {
                        (at(i + 1, j, k) - at(i - 1, j, k)) / (2.0 * info.spacing.x),
                        (at(i, j + 1, k) - at(i, j - 1, k)) / (2.0 * info.spacing.y),
                        (at(i, j, k + 1) - at(i, j, k - 1)) / (2.0 * info.spacing.z)};
    }

    void evaluate(const NodeTaps& tx, const NodeTaps& ty, const NodeTaps& tz, double& f,
                  glm::dvec3& g) const {
        f = 0.0;
        g = glm::dvec3(0.0);
        for (int c = 0; c < tz.count; ++c) {
            const int64_t k = tz.first + c;
            for (int b = 0; b < ty.count; ++b) {
                const int64_t j = ty.first + b;
                const double wzy = tz.w[c] * ty.w[b];
                const size_t row = index(tx.first, j, k);
                for (int a = 0; a < tx.count; ++a) {
                    const double w = wzy * tx.w[a];
                    f += w * double(v_.samples()[row + size_t(a)]);
                    g += w * g_[row + size_t(a)];
                }
            }
        }
    }

  private:
    size_t index(int64_t i, int64_t j, int64_t k) const {
        const auto& d = v_.info().dims;
        return size_t((k * d[1] + j) * d[0] + i);
    }
    double at(int64_t i, int64_t j, int64_t k) const {
        const auto& d = v_.info().dims;
        if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2]) return 0.0;
        return v_.at(i, j, k);
    }

    const InMemoryVolume& v_;
    std::vector<glm::dvec3> g_;
};

void checkArguments(const Camera& camera, int channels, int nodes) {
    if (camera.perspective() || axisOf(camera.forward()) < 0 || axisOf(camera.right()) < 0 ||
        axisOf(camera.up()) < 0)
        throw ArgumentError(
            "the shaded reference image needs an orthographic view along a volume axis: azimuth " +
            std::to_string(camera.view().azimuthDeg) + " and elevation " +
            std::to_string(camera.view().elevationDeg) +
            " degrees given; use an azimuth that is a multiple of 90 with elevation 0 or +-90");
    if (channels != 1 && channels != 3)
        throw ArgumentError("the reference has 1 or 3 channels, not " + std::to_string(channels));
    if (nodes < 1 || nodes > 8)
        throw ArgumentError("Gauss-Legendre nodes per piece: expected 1 to 8, got " +
                            std::to_string(nodes));
}

double massOf(const InMemoryVolume& volume) {
    double total = 0.0;
    for (float f : volume.samples()) total += f;
    if (!(total > 0.0))
        throw VolumeError(volume.info().name +
                          ": every sample is 0, so there is no density to render");
    return total;
}

// Each axis's quadrature nodes: the pieces between kernel knots and the
// pixel edges that cross the axis.
std::vector<AxisNodes> quadratureAxes(const VolumeInfo& info, const Camera& camera,
                                      KernelType kernel, const QuadratureRule& rule) {
    const ImageSize size = camera.size();
    const double p = camera.pixelSize();
    std::vector<AxisNodes> axes;
    for (int a = 0; a < 3; ++a) {
        std::vector<double> edges =
            pixelEdges(info, a, camera.right(), size.width, 0.5 * size.width, 1.0, p);
        const std::vector<double> rows =
            pixelEdges(info, a, camera.up(), size.height, 0.5 * size.height, -1.0, p);
        edges.insert(edges.end(), rows.begin(), rows.end());
        axes.push_back(axisNodes(info.dims[size_t(a)], kernelRadius(kernel), edges, rule));
    }
    return axes;
}

/// One worker's moments: the quadrature's weighted sums of w_c and w_c^2
/// per pixel and channel.
struct Moments {
    std::vector<double> first, second;
};

/// Adds the node at index coordinates `u` with density f, gradient g and
/// quadrature weight `weight` (f's share of the mass included) to `m`.
void addNode(const VolumeInfo& info, const Camera& camera, const ShadingScene& scene, int channels,
             const glm::dvec3& u, const glm::dvec3& g, double weight, Moments& m) {
    const ImageSize size = camera.size();
    const glm::dvec3 world = info.indexToWorld(u);
    const glm::dvec2 pixel = camera.project(world);
    const int px = int(std::floor(pixel.x)), py = int(std::floor(pixel.y));
    if (px < 0 || py < 0 || px >= size.width || py >= size.height) return;
    const double d =
        depthCueFactor(scene.depthCue, glm::dot(world, camera.forward()) / camera.radius());
    glm::dvec3 s(1.0);
    if (channels == 3) {
        const double length = glm::length(g);
        s = lambertShading(scene,
                           length > 0.0 ? std::optional<glm::dvec3>(-g / length) : std::nullopt);
    }
    const size_t at = (size_t(py) * size_t(size.width) + size_t(px)) * size_t(channels);
    for (int c = 0; c < channels; ++c) {
        const double w = s[c] * d;
        m.first[at + size_t(c)] += weight * w;
        m.second[at + size_t(c)] += weight * w * w;
    }
}

WeightedReference summed(const std::vector<Moments>& workers, int channels, size_t cells) {
    WeightedReference ref;
    ref.channels = channels;
    ref.mean.assign(cells, 0.0);
    ref.second.assign(cells, 0.0);
    for (const Moments& m : workers)
        for (size_t i = 0; i < m.first.size(); ++i) {
            ref.mean[i] += m.first[i];
            ref.second[i] += m.second[i];
        }
    return ref;
}

}  // namespace

WeightedReference shadedAxisImage(const InMemoryVolume& volume, KernelType kernel,
                                  const Camera& camera, const ShadingScene& unchecked, int channels,
                                  int nodes) {
    checkArguments(camera, channels, nodes);
    const VolumeInfo& info = volume.info();
    const ShadingScene scene = sceneInIndexFrame(validatedScene(unchecked), info.axes);
    const double total = massOf(volume);
    const std::vector<AxisNodes> axes = quadratureAxes(info, camera, kernel, gaussLegendre(nodes));
    const Field field(volume);
    std::vector<NodeTaps> taps[3];
    for (int a = 0; a < 3; ++a) taps[a] = nodeTaps(axes[size_t(a)], kernel, info.dims[size_t(a)]);
    const size_t cells = size_t(camera.size().pixels()) * size_t(channels);
    std::vector<Moments> workers(static_cast<size_t>(workerCount()));
    const AxisNodes &ax = axes[0], &ay = axes[1], &az = axes[2];
    parallelFor(0, int64_t(az.u.size()), 1, [&](int worker, int64_t begin, int64_t end) {
        Moments& m = workers[size_t(worker)];
        m.first.assign(cells, 0.0);
        m.second.assign(cells, 0.0);
        for (int64_t kz = begin; kz < end; ++kz)
            for (size_t ky = 0; ky < ay.u.size(); ++ky)
                for (size_t kx = 0; kx < ax.u.size(); ++kx) {
                    double f;
                    glm::dvec3 g;
                    field.evaluate(taps[0][kx], taps[1][ky], taps[2][size_t(kz)], f, g);
                    if (f == 0.0) continue;
                    const double weight = f * ax.w[kx] * ay.w[ky] * az.w[size_t(kz)] / total;
                    addNode(info, camera, scene, channels,
                            glm::dvec3(ax.u[kx], ay.u[ky], az.u[size_t(kz)]), g, weight, m);
                }
    });
    return summed(workers, channels, cells);
}

}  // namespace mcvr
