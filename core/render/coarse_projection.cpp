#include "core/render/coarse_projection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <glm/geometric.hpp>

#include "core/reference/gauss_legendre.h"
#include "core/render/face_projection.h"
#include "core/render/lattice_resampling.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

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

CoarseField::CoarseField(const CoarseGrid& grid) : factor_(grid.factor), fine_(grid.fine) {
    std::array<std::vector<AxisWeights>, 3> weights;
    for (size_t a = 0; a < 3; ++a) {
        nodes_[a] = axisNodes(grid.fine[a], grid.factor);
        for (size_t i = 0; i + 1 < nodes_[a].size(); ++i)
            inverseWidths_[a].push_back(1.0 / (nodes_[a][i + 1] - nodes_[a][i]));
        for (const double p : nodes_[a])
            weights[a].push_back(axisWeights(p, grid.fine[a], grid.factor, grid.dims[a]));
    }
    stride_ = {int64_t(nodes_[0].size()), int64_t(nodes_[1].size())};
    values_.resize(nodes_[0].size() * nodes_[1].size() * nodes_[2].size());
    parallelFor(0, int64_t(nodes_[2].size()), 4, [&](int, int64_t begin, int64_t end) {
        float* out = &values_[size_t(begin * stride_[0] * stride_[1])];
        for (int64_t c = begin; c < end; ++c) {
            const AxisWeights& z = weights[2][size_t(c)];
            for (const AxisWeights& y : weights[1])
                for (const AxisWeights& x : weights[0]) {
                    const auto row = [&](int64_t j, int64_t k) {
                        return x.w0 * grid.at(x.knot, j, k) + x.w1 * grid.at(x.next, j, k);
                    };
                    const auto plane = [&](int64_t k) {
                        return y.w0 * row(y.knot, k) + y.w1 * row(y.next, k);
                    };
                    *out++ = float(z.w0 * plane(z.knot) + z.w1 * plane(z.next));
                }
        }
    });
    // Every node is a whole voxel index, so each unit interval [p, p + 1)
    // lies in one box: a ray's first box is a table look-up.
    for (size_t a = 0; a < 3; ++a)
        for (size_t box = 0; box + 1 < nodes_[a].size(); ++box)
            for (double p = nodes_[a][box]; p < nodes_[a][box + 1]; p += 1.0)
                boxOfUnit_[a].push_back(int64_t(box));
}

glm::dvec3 CoarseField::supportHi() const {
    return glm::dvec3(double(fine_[0]), double(fine_[1]), double(fine_[2]));
}

double CoarseField::integrate(const CellRay& ray) const {
    return ray.depthWeighted ? walk<3, true>(ray) : walk<2, false>(ray);
}

const std::vector<float>& CoarseField::linesAlong(int axis) const {
    const size_t a = size_t(axis);
    std::call_once(linesMade_[a], [&] {
        const size_t p = a == 0 ? 1 : 0, q = a == 2 ? 1 : 2;
        const std::array<int64_t, 3> stride{1, stride_[0], stride_[0] * stride_[1]};
        const int64_t np = int64_t(nodes_[p].size()), nq = int64_t(nodes_[q].size()),
                      nj = int64_t(nodes_[a].size());
        lines_[a].resize(values_.size());
        parallelFor(0, nq, 4, [&](int, int64_t begin, int64_t end) {
            for (int64_t iq = begin; iq < end; ++iq)
                for (int64_t ip = 0; ip < np; ++ip) {
                    const float* in = &values_[size_t(iq * stride[q] + ip * stride[p])];
                    float* out = &lines_[a][size_t((iq * np + ip) * nj)];
                    for (int64_t j = 0; j < nj; ++j) out[j] = in[j * stride[a]];
                }
        });
    });
    return lines_[a];
}

namespace {

/// A box's corner values and where the ray is in it: the fractions along
/// each axis of its nodes, f(t) = (origin + t direction - lo) * scale.
struct BoxPiece {
    const float* corner = nullptr;
    int64_t sy = 0, sz = 0;
    double lo[3] = {}, scale[3] = {};
};

/// The integral over [ta, tb] of h (times t^2 for Depth) inside one box,
/// by the Gauss-Legendre rule gx, gw on [0, 1], exact for its degree.
template <int Nodes, bool Depth>
double boxIntegral(const BoxPiece& box, const CellRay& ray, double ta, double tb,
                   const std::array<double, Nodes>& gx, const std::array<double, Nodes>& gw) {
    const float* c = box.corner;
    const int64_t sy = box.sy, sz = box.sz;
    const double c000 = c[0], c100 = c[1], c010 = c[sy], c110 = c[sy + 1];
    const double c001 = c[sz], c101 = c[sz + 1], c011 = c[sz + sy], c111 = c[sz + sy + 1];
    double fa[3], fd[3];
    for (int k = 0; k < 3; ++k) {
        fa[k] = (ray.origin[k] + ta * ray.direction[k] - box.lo[k]) * box.scale[k];
        fd[k] = (tb - ta) * ray.direction[k] * box.scale[k];
    }
    double sum = 0.0;
    for (size_t n = 0; n < size_t(Nodes); ++n) {
        const double f0 = fa[0] + gx[n] * fd[0], f1 = fa[1] + gx[n] * fd[1],
                     f2 = fa[2] + gx[n] * fd[2];
        const double x00 = c000 + f0 * (c100 - c000), x10 = c010 + f0 * (c110 - c010);
        const double x01 = c001 + f0 * (c101 - c001), x11 = c011 + f0 * (c111 - c011);
        const double y0 = x00 + f1 * (x10 - x00), y1 = x01 + f1 * (x11 - x01);
        const double v = y0 + f2 * (y1 - y0);
        if constexpr (Depth) {
            const double t = ta + (tb - ta) * gx[n];
            sum += gw[n] * v * t * t;
        } else {
            sum += gw[n] * v;
        }
    }
    return sum * (tb - ta);
}

}  // namespace

// The walk keeps each axis's box, its next boundary and the box's corner
// offset up to date by one step at a time; the axis to step is chosen by
// comparisons that compile to conditional moves, since which face a ray
// leaves by follows no pattern a branch predictor could learn.
template <int Nodes, bool Depth>
double CoarseField::walk(const CellRay& ray) const {
    static const QuadratureRule rule = gaussLegendre(Nodes);
    static const std::array<double, Nodes> gx = ruleArray<Nodes>(rule.x),
                                           gw = ruleArray<Nodes>(rule.w);
    const glm::dvec3 start = ray.origin + ray.tMin * ray.direction;
    const int64_t stride[3] = {1, stride_[0], stride_[0] * stride_[1]};
    BoxPiece box{nullptr, stride[1], stride[2]};
    int64_t cell[3], last[3], offset = 0, dir[3], ahead[3];
    double next[3], inverse[3];
    for (int a = 0; a < 3; ++a) {
        const std::vector<double>& p = nodes_[size_t(a)];
        last[a] = int64_t(p.size()) - 2;
        const std::vector<int64_t>& boxes = boxOfUnit_[size_t(a)];
        const double unit = std::clamp(std::floor(start[a]) + 1.0, 0.0, double(boxes.size() - 1));
        cell[a] = boxes[size_t(unit)];
        offset += cell[a] * stride[a];
        const double d = ray.direction[a];
        dir[a] = d > 0.0 ? 1 : d < 0.0 ? -1 : 0;
        ahead[a] = d > 0.0 ? 1 : 0;
        inverse[a] = d != 0.0 ? 1.0 / d : 0.0;
        next[a] = d != 0.0 ? (p[size_t(cell[a] + ahead[a])] - ray.origin[a]) * inverse[a]
                           : std::numeric_limits<double>::infinity();
        box.lo[a] = p[size_t(cell[a])];
        box.scale[a] = inverseWidths_[size_t(a)][size_t(cell[a])];
    }
    double t = ray.tMin, sum = 0.0;
    for (;;) {
        int a = next[1] < next[0] ? 1 : 0;
        a = next[2] < next[a] ? 2 : a;
        const double tb = std::min(next[a], ray.tMax);
        box.corner = values_.data() + offset;
        if (tb > t) sum += boxIntegral<Nodes, Depth>(box, ray, t, tb, gx, gw);
        if (next[a] >= ray.tMax) break;
        t = tb;
        cell[a] += dir[a];
        if (cell[a] < 0 || cell[a] > last[a]) break;
        offset += dir[a] * stride[a];
        const double* p = nodes_[size_t(a)].data();
        box.lo[a] = p[cell[a]];
        box.scale[a] = inverseWidths_[size_t(a)][size_t(cell[a])];
        next[a] = (p[cell[a] + ahead[a]] - ray.origin[a]) * inverse[a];
    }
    return sum;
}

namespace {

/// Projected cells per lattice step at factor K = 2, 4, 8: what keeps the
/// lattice's interpolant within a tenth of a gray level RMS of the exact
/// image, and every pixel within 2, on the CT volumes (coarse_projection_test).
/// A coarser grid needs relatively more rays: its h follows fewer, larger
/// cells whose kinks are sharper.
double cellsPerStep(int factor) {
    return factor <= 2 ? 1.25 : factor <= 4 ? 1.65 : 2.6;
}

/// Below this view-direction component along some axis (in voxel
/// coordinates, normalized) the kinks of h at that axis's faces project to
/// nearly straight lines of the image, which interpolation smears: the
/// lattice then shrinks in proportion.
constexpr double kObliqueAxis = 0.34;
constexpr int kMaxLatticeStep = 8;

/// World size of a pixel at the volume's centre; in perspective no nearer
/// than a bounding-sphere radius from the eye, so that a camera inside or
/// close to the volume sizes the lattice by the cells a radius away.
double centrePixelSize(const Camera& camera) {
    if (!camera.perspective()) return camera.pixelSize();
    const double depth = std::max(camera.view().distance, 1.0) * camera.baseRadius();
    return depth * 2.0 * camera.tanHalfFov() / camera.size().height;
}

/// The size in pixels of a coarse cell's shortest side at the volume's centre.
double projectedCellPixels(const Camera& camera, const VolumeInfo& volume, int factor) {
    const glm::dvec3 s = volume.spacing;
    return factor * std::min({s.x, s.y, s.z}) / centrePixelSize(camera);
}

/// The smallest component of the view axis in voxel coordinates.
double leastAxisComponent(const Camera& camera, const VolumeInfo& volume) {
    const glm::dvec3 d = glm::normalize(camera.forward() / volume.spacing);
    return std::min({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
}

std::vector<double> pixelRule(const CoarseField& field, const Camera& camera,
                              const CameraRays& rays, double scale,
                              const CoarseProjectionOptions& options) {
    const RayIntegral integral = [&field](const CellRay& ray) { return field.integrate(ray); };
    return pixelRuleImage(camera, rays, integral, KernelType::Tent, scale, options.pixel);
}

/// The pixel rule's image with the midpoint rule's leading error added
/// back: a pixel's mean exceeds its centre value by (f_xx + f_yy) / 24 in
/// pixel units, which the image's own second differences estimate. Where
/// cells project to about a pixel, h curves on that scale and a ray a pixel
/// alone is off by tenths of a gray level; the sum over the image is kept
/// (the differences are one-sided at its border).
std::vector<double> curvatureCorrected(const std::vector<double>& centres, ImageSize size) {
    std::vector<double> out(centres.size());
    const int w = size.width, h = size.height;
    const auto at = [&](int x, int y) {
        return centres[size_t(std::clamp(y, 0, h - 1)) * size_t(w) +
                       size_t(std::clamp(x, 0, w - 1))];
    };
    parallelFor(0, h, 16, [&](int, int64_t y0, int64_t y1) {
        for (int y = int(y0); y < int(y1); ++y)
            for (int x = 0; x < w; ++x) {
                const double c = at(x, y);
                const double laplacian =
                    at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1) - 4.0 * c;
                out[size_t(y) * size_t(w) + size_t(x)] = c + laplacian / 24.0;
            }
    });
    return out;
}

/// Every pixel by the pixel rule: one ray through its centre, corrected by
/// curvatureCorrected, where a cell spans a pixel or more; where cells are
/// smaller h varies inside a pixel faster than a Laplacian can tell, and 2 x
/// 2 rays extrapolated from the centre one take its place.
std::vector<double> pixelMeans(const CoarseField& field, const Camera& camera,
                               const VolumeInfo& volume, const CameraRays& rays, double scale,
                               CoarseProjectionOptions options) {
    if (options.pixel.subpixels != 1) return pixelRule(field, camera, rays, scale, options);
    if (projectedCellPixels(camera, volume, field.factor()) < 1.0) {
        options.pixel = {.subpixels = 2, .extrapolate = true};
        return pixelRule(field, camera, rays, scale, options);
    }
    return curvatureCorrected(pixelRule(field, camera, rays, scale, options), camera.size());
}

}  // namespace

int coarseLatticeStep(const Camera& camera, const VolumeInfo& volume, int factor) {
    const double cell = projectedCellPixels(camera, volume, factor);
    const double oblique = std::min(1.0, leastAxisComponent(camera, volume) / kObliqueAxis);
    const double step = std::floor(cell * oblique / cellsPerStep(factor));
    return int(std::clamp(step, 1.0, double(kMaxLatticeStep)));
}

std::vector<double> coarseProjection(const CoarseGrid& grid, const CloudHeader& cloud,
                                     const Camera& camera, const CoarseProjectionOptions& options) {
    if (!cloud.residual) throw ArgumentError("cloud " + cloud.contentHash() + " is not residual");
    if (grid.fine != cloud.volume.dims || grid.factor != cloud.residual->factor)
        throw ArgumentError("the coarse grid is not the one of cloud " + cloud.contentHash());
    return coarseProjection(CoarseField(grid), cloud, camera, options);
}

std::vector<double> coarseProjection(const CoarseField& field, const CloudHeader& cloud,
                                     const Camera& camera, const CoarseProjectionOptions& options) {
    if (!cloud.residual) throw ArgumentError("cloud " + cloud.contentHash() + " is not residual");
    if (field.fine() != cloud.volume.dims || field.factor() != cloud.residual->factor)
        throw ArgumentError("the coarse grid is not the one of cloud " + cloud.contentHash());
    const CameraRays rays(camera, cloud.volume, 0.0, field.supportLo(), field.supportHi());
    const glm::dvec3 s = cloud.volume.spacing;
    const double mass = cloud.residual->densityMass * s.x * s.y * s.z;
    if (!(mass > 0.0)) return std::vector<double>(size_t(camera.size().pixels()), 0.0);
    const double scale = rays.pixelMeasure() / mass;
    if (options.rule == CoarseRule::PixelRule)
        return pixelRule(field, camera, rays, scale, options);
    const std::optional<FaceAlignment> alignment = faceAlignment(camera);
    if (alignment && options.latticeStep == 0)
        return faceProjection(
            field, rays, camera, *alignment, scale,
            options.faceSubrays > 0 ? options.faceSubrays : faceSubraysFor(camera, *alignment));
    const int step = options.latticeStep > 0
                         ? options.latticeStep
                         : coarseLatticeStep(camera, cloud.volume, field.factor());
    if (step < 2) return pixelMeans(field, camera, cloud.volume, rays, scale, options);
    PixelLattice lattice(camera.size(), step);
    fillLattice(lattice, [&](double x, double y) {
        CellRay ray;
        return rays.ray({x, y}, &ray) ? field.integrate(ray) * scale : 0.0;
    });
    return latticePixelMeans(lattice, camera.size());
}

std::vector<double> coarsePreviewProjection(const CoarseGrid& preview, const CloudHeader& cloud,
                                            const Camera& camera) {
    if (!cloud.residual) throw ArgumentError("cloud " + cloud.contentHash() + " is not residual");
    CloudHeader spaced = cloud;
    spaced.residual->factor = preview.factor;
    return coarseProjection(preview, spaced, camera);
}

}  // namespace mcvr
