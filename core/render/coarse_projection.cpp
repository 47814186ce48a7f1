#include "core/render/coarse_projection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/reference/gauss_legendre.h"
#include "core/util/error.h"

namespace mcvr {

namespace {

/// The node positions along an axis of n voxels (see CoarseField).
std::vector<double> axisNodes(int64_t n, int factor) {
    std::vector<double> nodes{-1.0};
    for (int64_t p = 0; p < n - 1; p += factor) nodes.push_back(double(p));
    nodes.push_back(double(n - 1));
    nodes.push_back(double(n));
    return nodes;
}

/// g's weights along one axis at a node: knot j with 1 - t, knot j + 1 with
/// t, as predictSlice interpolates; both 0 on the outer nodes.
struct AxisWeights {
    int64_t knot = 0, next = 0;
    double w0 = 0.0, w1 = 0.0;
};

AxisWeights axisWeights(double position, int64_t n, int factor, int64_t knots) {
    if (position < 0.0 || position > double(n - 1)) return {};
    const int64_t p = int64_t(position);
    const int64_t j = std::min<int64_t>(p / factor, knots - 1);
    const double t = j + 1 < knots ? double(p - j * factor) / factor : 0.0;
    return {j, std::min(j + 1, knots - 1), 1.0 - t, t};
}

template <int N>
std::array<double, N> ruleArray(const std::vector<double>& v) {
    std::array<double, N> a{};
    std::copy_n(v.begin(), N, a.begin());
    return a;
}

}  // namespace

CoarseField::CoarseField(const CoarseGrid& grid) : fine_(grid.fine) {
    std::array<std::vector<AxisWeights>, 3> weights;
    for (size_t a = 0; a < 3; ++a) {
        nodes_[a] = axisNodes(grid.fine[a], grid.factor);
        for (size_t i = 0; i + 1 < nodes_[a].size(); ++i)
            inverseWidths_[a].push_back(1.0 / (nodes_[a][i + 1] - nodes_[a][i]));
        for (const double p : nodes_[a])
            weights[a].push_back(axisWeights(p, grid.fine[a], grid.factor, grid.dims[a]));
    }
    stride_ = {int64_t(nodes_[0].size()), int64_t(nodes_[1].size())};
    values_.reserve(nodes_[0].size() * nodes_[1].size() * nodes_[2].size());
    for (const AxisWeights& z : weights[2])
        for (const AxisWeights& y : weights[1])
            for (const AxisWeights& x : weights[0]) {
                const auto row = [&](int64_t j, int64_t k) {
                    return x.w0 * grid.at(x.knot, j, k) + x.w1 * grid.at(x.next, j, k);
                };
                const auto plane = [&](int64_t k) {
                    return y.w0 * row(y.knot, k) + y.w1 * row(y.next, k);
                };
                values_.push_back(float(z.w0 * plane(z.knot) + z.w1 * plane(z.next)));
            }
}

glm::dvec3 CoarseField::supportHi() const {
    return glm::dvec3(double(fine_[0]), double(fine_[1]), double(fine_[2]));
}

double CoarseField::integrate(const CellRay& ray) const {
    return ray.depthWeighted ? walk<3, true>(ray) : walk<2, false>(ray);
}

template <int Nodes, bool Depth>
double CoarseField::segment(const int64_t cell[3], const CellRay& ray, double ta, double tb) const {
    static const QuadratureRule rule = gaussLegendre(Nodes);
    static const std::array<double, Nodes> gx = ruleArray<Nodes>(rule.x),
                                           gw = ruleArray<Nodes>(rule.w);
    const int64_t sy = stride_[0], sz = stride_[0] * stride_[1];
    const float* c = &values_[size_t(cell[2] * sz + cell[1] * sy + cell[0])];
    const double c000 = c[0], c100 = c[1], c010 = c[sy], c110 = c[sy + 1];
    const double c001 = c[sz], c101 = c[sz + 1], c011 = c[sz + sy], c111 = c[sz + sy + 1];
    double lo[3], scale[3];
    for (size_t k = 0; k < 3; ++k) {
        lo[k] = nodes_[k][size_t(cell[k])];
        scale[k] = inverseWidths_[k][size_t(cell[k])];
    }
    double sum = 0.0;
    for (size_t n = 0; n < size_t(Nodes); ++n) {
        const double t = ta + (tb - ta) * gx[n];
        double f[3];
        for (int k = 0; k < 3; ++k)
            f[k] = (ray.origin[k] + t * ray.direction[k] - lo[k]) * scale[k];
        const double x00 = c000 + f[0] * (c100 - c000), x10 = c010 + f[0] * (c110 - c010);
        const double x01 = c001 + f[0] * (c101 - c001), x11 = c011 + f[0] * (c111 - c011);
        const double y0 = x00 + f[1] * (x10 - x00), y1 = x01 + f[1] * (x11 - x01);
        const double v = y0 + f[2] * (y1 - y0);
        sum += gw[n] * (Depth ? v * t * t : v);
    }
    return sum * (tb - ta);
}

template <int Nodes, bool Depth>
double CoarseField::walk(const CellRay& ray) const {
    int64_t cell[3], last[3];
    double next[3];
    const glm::dvec3 start = ray.origin + ray.tMin * ray.direction;
    const auto boundary = [&](int a) {
        const double d = ray.direction[a];
        const std::vector<double>& p = nodes_[size_t(a)];
        return d > 0.0   ? (p[size_t(cell[a] + 1)] - ray.origin[a]) / d
               : d < 0.0 ? (p[size_t(cell[a])] - ray.origin[a]) / d
                         : std::numeric_limits<double>::infinity();
    };
    for (int a = 0; a < 3; ++a) {
        const std::vector<double>& p = nodes_[size_t(a)];
        last[a] = int64_t(p.size()) - 2;
        const int64_t above = std::upper_bound(p.begin(), p.end(), start[a]) - p.begin();
        cell[a] = std::clamp<int64_t>(above - 1, 0, last[a]);
        next[a] = boundary(a);
    }
    double t = ray.tMin, sum = 0.0;
    for (;;) {
        const int a = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
        const double tb = std::min(next[a], ray.tMax);
        if (tb > t) sum += segment<Nodes, Depth>(cell, ray, t, tb);
        if (next[a] >= ray.tMax) break;
        t = tb;
        cell[a] += ray.direction[a] > 0.0 ? 1 : -1;
        if (cell[a] < 0 || cell[a] > last[a]) break;
        next[a] = boundary(a);
    }
    return sum;
}

std::vector<double> coarseProjection(const CoarseGrid& grid, const CloudHeader& cloud,
                                     const Camera& camera, const CoarseProjectionOptions& options) {
    if (!cloud.residual) throw ArgumentError("cloud " + cloud.contentHash() + " is not residual");
    if (grid.fine != cloud.volume.dims || grid.factor != cloud.residual->factor)
        throw ArgumentError("the coarse grid is not the one of cloud " + cloud.contentHash());
    const CoarseField field(grid);
    const CameraRays rays(camera, cloud.volume, 0.0, field.supportLo(), field.supportHi());
    const glm::dvec3 s = cloud.volume.spacing;
    const double mass = cloud.residual->densityMass * s.x * s.y * s.z;
    if (!(mass > 0.0)) return std::vector<double>(size_t(camera.size().pixels()), 0.0);
    const RayIntegral integral = [&field](const CellRay& ray) { return field.integrate(ray); };
    return pixelRuleImage(camera, rays, integral, KernelType::Tent, rays.pixelMeasure() / mass,
                          options.pixel);
}

}  // namespace mcvr
