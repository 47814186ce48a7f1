#include "core/render/face_projection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <glm/geometric.hpp>

#include "core/reference/gauss_legendre.h"
#include "core/render/coarse_projection.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

/// How far off a grid axis an image axis may be, relative to its length:
/// over the few thousand voxels a ray crosses, the drift in A stays far
/// below a millionth of a voxel.
constexpr double kAligned = 1e-9;

bool alongAxis(const glm::dvec3& v, int axis) {
    const double limit = kAligned * glm::length(v);
    for (int a = 0; a < 3; ++a)
        if (a != axis && std::abs(v[a]) > limit) return false;
    return true;
}

/// Node indices and weights: a pixel line's mean over its extent in A.
using Weights = std::vector<std::pair<int, double>>;

/// The mean over [a, b] of the piecewise linear interpolant on `nodes` (0
/// outside them), as weights of the node values: on each overlapped
/// interval the mean of a linear function is its value at the midpoint.
Weights meanWeights(const std::vector<double>& nodes, double a, double b) {
    if (a > b) std::swap(a, b);
    Weights w;
    if (!(b > a)) return w;
    const auto first = std::upper_bound(nodes.begin(), nodes.end(), a);
    for (size_t j = size_t(std::max<ptrdiff_t>(first - nodes.begin() - 1, 0));
         j + 1 < nodes.size() && nodes[j] < b; ++j) {
        const double lo = std::max(a, nodes[j]), hi = std::min(b, nodes[j + 1]);
        if (!(hi > lo)) continue;
        const double f = (0.5 * (lo + hi) - nodes[j]) / (nodes[j + 1] - nodes[j]);
        const double share = (hi - lo) / (b - a);
        w.emplace_back(int(j), share * (1.0 - f));
        w.emplace_back(int(j + 1), share * f);
    }
    return w;
}

/// The geometry of one view: the grid axis A, the plane's axes P < Q, and
/// how pixel coordinates map to strips and lines.
struct Layout {
    FaceAlignment alignment;
    int p = 0, q = 0;
    int strips = 0, lines = 0;

    Layout(FaceAlignment a, ImageSize size)
        : alignment(a),
          p(a.axis == 0 ? 1 : 0),
          q(a.axis == 2 ? 1 : 2),
          strips(a.rows ? size.width : size.height),
          lines(a.rows ? size.height : size.width) {}

    /// The pixel point at strip coordinate s and line coordinate l.
    glm::dvec2 point(double s, double l) const {
        return alignment.rows ? glm::dvec2(s, l) : glm::dvec2(l, s);
    }
    size_t pixel(int strip, int line, int width) const {
        return alignment.rows ? size_t(line) * size_t(width) + size_t(strip)
                              : size_t(strip) * size_t(width) + size_t(line);
    }
};

/// Per pixel line, its weights of the nodes along A.
std::vector<Weights> lineWeights(const CoarseField& field, const CameraRays& rays,
                                 const Layout& layout) {
    const int a = layout.alignment.axis;
    const double middle = 0.5 * layout.strips;
    std::vector<Weights> lines;
    for (int l = 0; l < layout.lines; ++l)
        lines.push_back(meanWeights(field.nodes(a), rays.line(layout.point(middle, l)).origin[a],
                                    rays.line(layout.point(middle, l + 1)).origin[a]));
    return lines;
}

/// The box of `nodes` a ray at x going `d` enters.
int64_t boxAt(const std::vector<double>& nodes, double x, double d) {
    const auto it = d < 0.0 ? std::lower_bound(nodes.begin(), nodes.end(), x)
                            : std::upper_bound(nodes.begin(), nodes.end(), x);
    return std::clamp<int64_t>(it - nodes.begin() - 1, 0, int64_t(nodes.size()) - 2);
}

/// A 2-D ray o + t d through the plane (P, Q), clipped to [tMin, tMax].
struct PlaneRay {
    double o[2] = {}, d[2] = {};
    double tMin = -std::numeric_limits<double>::infinity();
    double tMax = std::numeric_limits<double>::infinity();
};

/// Clips the ray to the nodes' span; false when it misses.
bool clip(PlaneRay& r, const std::vector<double>* nodes[2]) {
    for (int k = 0; k < 2; ++k) {
        const double lo = nodes[k]->front(), hi = nodes[k]->back();
        if (r.d[k] == 0.0) {
            if (r.o[k] < lo || r.o[k] >= hi) return false;
            continue;
        }
        double t0 = (lo - r.o[k]) / r.d[k], t1 = (hi - r.o[k]) / r.d[k];
        if (t0 > t1) std::swap(t0, t1);
        r.tMin = std::max(r.tMin, t0);
        r.tMax = std::min(r.tMax, t1);
    }
    return r.tMax > r.tMin;
}

/// The weights of a strip's nodes in the plane: a dense grid of them and
/// the list of those set, in the order the walks first reached them.
class PlaneWeights {
  public:
    PlaneWeights(int64_t np, int64_t nq) : np_(np), dense_(size_t(np * nq), 0.0) {}

    void add(int64_t ip, int64_t iq, double w) {
        const size_t i = size_t(iq * np_ + ip);
        if (dense_[i] == 0.0) touched_.push_back(i);
        dense_[i] += w;
    }
    /// Adds the segment [ta, tb] of `r` through box (ip, iq): the integral of
    /// each corner's bilinear weight, closed form since the fractions fp, fq
    /// are linear along it.
    void addSegment(const PlaneRay& r, double ta, double tb, int64_t ip, int64_t iq,
                    const std::vector<double>* nodes[2], double weight);
    /// Calls fn(node, weight) for every node set, then clears them.
    template <class Fn>
    void drain(Fn fn) {
        for (const size_t i : touched_) {
            fn(i, dense_[i]);
            dense_[i] = 0.0;
        }
        touched_.clear();
    }

  private:
    int64_t np_;
    std::vector<double> dense_;
    std::vector<size_t> touched_;
};

void PlaneWeights::addSegment(const PlaneRay& r, double ta, double tb, int64_t ip, int64_t iq,
                              const std::vector<double>* nodes[2], double weight) {
    double f0[2], df[2];
    const int64_t box[2] = {ip, iq};
    for (int k = 0; k < 2; ++k) {
        const double lo = (*nodes[k])[size_t(box[k])];
        const double width = (*nodes[k])[size_t(box[k] + 1)] - lo;
        f0[k] = (r.o[k] + ta * r.d[k] - lo) / width;
        df[k] = (tb - ta) * r.d[k] / width;
    }
    const double length = (tb - ta) * weight;
    const double mp = f0[0] + 0.5 * df[0], mq = f0[1] + 0.5 * df[1];
    const double mpq = f0[0] * f0[1] + 0.5 * (f0[0] * df[1] + f0[1] * df[0]) + df[0] * df[1] / 3.0;
    add(ip, iq, length * (1.0 - mp - mq + mpq));
    add(ip + 1, iq, length * (mp - mpq));
    add(ip, iq + 1, length * (mq - mpq));
    add(ip + 1, iq + 1, length * mpq);
}

/// Walks `r` (clipped) box by box through the plane's cells, its weights
/// times `weight`.
void walkPlane(const PlaneRay& r, const std::vector<double>* nodes[2], double weight,
               PlaneWeights& weights) {
    int64_t box[2], last[2];
    for (int k = 0; k < 2; ++k) {
        box[k] = boxAt(*nodes[k], r.o[k] + r.tMin * r.d[k], r.d[k]);
        last[k] = int64_t(nodes[k]->size()) - 2;
    }
    const auto exit = [&](int k) {
        if (r.d[k] == 0.0) return std::numeric_limits<double>::infinity();
        const double face = (*nodes[k])[size_t(box[k] + (r.d[k] > 0.0 ? 1 : 0))];
        return (face - r.o[k]) / r.d[k];
    };
    double t = r.tMin;
    for (;;) {
        const double next[2] = {exit(0), exit(1)};
        const int k = next[1] < next[0] ? 1 : 0;
        const double tb = std::min(next[k], r.tMax);
        if (tb > t) weights.addSegment(r, t, tb, box[0], box[1], nodes, weight);
        if (next[k] >= r.tMax) return;
        t = tb;
        box[k] += r.d[k] > 0.0 ? 1 : -1;
        if (box[k] < 0 || box[k] > last[k]) return;
    }
}

/// The 2-D ray of the line through pixel point `at`, its direction's
/// components below kAligned of its length made 0.
PlaneRay planeRay(const CameraRays& rays, const Layout& layout, glm::dvec2 at) {
    const CellRay line = rays.line(at);
    PlaneRay r;
    r.o[0] = line.origin[layout.p];
    r.o[1] = line.origin[layout.q];
    r.d[0] = line.direction[layout.p];
    r.d[1] = line.direction[layout.q];
    const double limit = kAligned * std::hypot(r.d[0], r.d[1]);
    for (double& d : r.d)
        if (std::abs(d) <= limit) d = 0.0;
    return r;
}

/// Walks the strip's rays into `weights`: where its rays run along a plane
/// axis (a view along a grid axis) the strip's mean across them is that of
/// a piecewise linear function of the other axis, exact from the rays on
/// its nodes; else the midpoint rule over `subrays` rays.
void walkStrip(const CameraRays& rays, const Layout& layout, int strip, int subrays,
               const std::vector<double>* nodes[2], PlaneWeights& weights) {
    const double middle = 0.5 * layout.lines;
    PlaneRay r = planeRay(rays, layout, layout.point(strip + 0.5, middle));
    for (int k = 0; k < 2; ++k) {
        if (r.d[1 - k] != 0.0) continue;
        const double a = planeRay(rays, layout, layout.point(strip, middle)).o[1 - k];
        const double b = planeRay(rays, layout, layout.point(strip + 1, middle)).o[1 - k];
        for (const auto& [node, w] : meanWeights(*nodes[1 - k], a, b)) {
            PlaneRay on = r;
            on.o[1 - k] = (*nodes[1 - k])[size_t(node)];
            if (clip(on, nodes)) walkPlane(on, nodes, w, weights);
        }
        return;
    }
    const QuadratureRule rule = gaussLegendre(subrays);
    for (int m = 0; m < subrays; ++m) {
        r = planeRay(rays, layout, layout.point(strip + rule.x[size_t(m)], middle));
        if (clip(r, nodes)) walkPlane(r, nodes, rule.w[size_t(m)], weights);
    }
}

/// The strip's integrals on every node plane: `out`[j] for node j along A.
/// In single precision, twice the lanes of double: its rounding, a few
/// millionths of a strip's integral, is far below a gray level's.
void stripIntegrals(const CoarseField& field, const CameraRays& rays, const Layout& layout,
                    int strip, int subrays, PlaneWeights& weights, std::vector<float>& out) {
    const std::vector<double>* nodes[2] = {&field.nodes(layout.p), &field.nodes(layout.q)};
    walkStrip(rays, layout, strip, subrays, nodes, weights);
    const std::vector<float>& lines = field.linesAlong(layout.alignment.axis);
    const size_t nj = out.size();
    std::fill(out.begin(), out.end(), 0.0f);
    float* sum = out.data();
    weights.drain([&](size_t node, double w) {
        const float* v = &lines[node * nj];
        const float weight = float(w);
        for (size_t j = 0; j < nj; ++j) sum[j] += weight * v[j];
    });
}

}  // namespace

std::optional<FaceAlignment> faceAlignment(const Camera& camera) {
    if (camera.perspective()) return std::nullopt;
    for (int a = 0; a < 3; ++a)
        if (alongAxis(camera.up(), a)) return FaceAlignment{a, true};
    for (int a = 0; a < 3; ++a)
        if (alongAxis(camera.right(), a)) return FaceAlignment{a, false};
    return std::nullopt;
}

int faceSubraysFor(const Camera& camera, FaceAlignment alignment) {
    constexpr double kNearAxis = 0.1;
    const glm::dvec3& d = camera.forward();
    const int p = alignment.axis == 0 ? 1 : 0, q = alignment.axis == 2 ? 1 : 2;
    const double minor = std::min(std::abs(d[p]), std::abs(d[q]));
    const double major = std::max(std::abs(d[p]), std::abs(d[q]));
    return minor < kNearAxis * major ? 4 : 2;
}

std::vector<double> faceProjection(const CoarseField& field, const CameraRays& rays,
                                   const Camera& camera, FaceAlignment alignment, double scale,
                                   int subrays) {
    if (subrays < 1)
        throw ArgumentError(std::to_string(subrays) + " rays across a strip; expected >= 1");
    const Layout layout(alignment, camera.size());
    const std::vector<Weights> lines = lineWeights(field, rays, layout);
    const int64_t np = int64_t(field.nodes(layout.p).size()),
                  nq = int64_t(field.nodes(layout.q).size());
    const size_t nj = field.nodes(alignment.axis).size();
    field.linesAlong(alignment.axis);
    std::vector<double> image(size_t(camera.size().pixels()), 0.0);
    parallelFor(0, layout.strips, 4, [&](int, int64_t begin, int64_t end) {
        PlaneWeights weights(np, nq);
        std::vector<float> integrals(nj);
        for (int64_t s = begin; s < end; ++s) {
            stripIntegrals(field, rays, layout, int(s), subrays, weights, integrals);
            for (int l = 0; l < layout.lines; ++l) {
                double sum = 0.0;
                for (const auto& [j, w] : lines[size_t(l)]) sum += w * double(integrals[size_t(j)]);
                image[layout.pixel(int(s), l, camera.size().width)] = sum * scale;
            }
        }
    });
    return image;
}

}  // namespace mcvr
