#include "core/reference/ray_integral.h"

#include "core/reference/kernel_cells.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mcvr {

namespace {

/// Gauss-Legendre nodes and weights on [0, 1]: N nodes integrate
/// polynomials of degree 2N - 1 exactly.
template <int N>
struct GaussLegendre;
template <>
struct GaussLegendre<1> {
    static constexpr double x[1] = {0.5};
    static constexpr double w[1] = {1.0};
};
template <>
struct GaussLegendre<2> {
    static constexpr double x[2] = {0.21132486540518711775, 0.78867513459481288225};
    static constexpr double w[2] = {0.5, 0.5};
};
template <>
struct GaussLegendre<3> {
    static constexpr double x[3] = {0.11270166537925831148, 0.5, 0.88729833462074168852};
    static constexpr double w[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
};
template <>
struct GaussLegendre<5> {
    static constexpr double x[5] = {0.04691007703066800360, 0.23076534494715845448, 0.5,
                                    0.76923465505284154552, 0.95308992296933199640};
    static constexpr double w[5] = {0.11846344252809454376, 0.23931433524968323402,
                                    0.28444444444444444444, 0.23931433524968323402,
                                    0.11846344252809454376};
};
template <>
struct GaussLegendre<6> {
    static constexpr double x[6] = {0.03376524289842398609, 0.16939530676686774317,
                                    0.38069040695840154568, 0.61930959304159845432,
                                    0.83060469323313225683, 0.96623475710157601391};
    static constexpr double w[6] = {0.08566224618958517252, 0.18038078652406930378,
                                    0.23395696728634552369, 0.23395696728634552369,
                                    0.18038078652406930378, 0.08566224618958517252};
};

template <class Cell, int Nodes, bool Depth>
double segmentIntegral(const Cell& cell, const CellRay& ray, const glm::dvec3& corner, double ta,
                       double tb) {
    using G = GaussLegendre<Nodes>;
    const double h = tb - ta;
    double sum = 0.0;
    for (int n = 0; n < Nodes; ++n) {
        const double t = ta + h * G::x[n];
        const double v = cell(ray.origin + t * ray.direction - corner);
        sum += G::w[n] * (Depth ? v * t * t : v);
    }
    return sum * h;
}

template <class Cell, int Nodes, bool Depth>
double walk(const ReconstructedDensity& density, const CellRay& ray, uint64_t* segments) {
    const glm::dvec3 lo = density.supportLo(), hi = density.supportHi();
    int64_t cell[3], step[3], first[3], last[3];
    double next[3];
    const glm::dvec3 start = ray.origin + ray.tMin * ray.direction;
    for (int a = 0; a < 3; ++a) {
        first[a] = int64_t(lo[a]);
        last[a] = int64_t(hi[a]) - 1;
        cell[a] = std::clamp(int64_t(std::floor(start[a])), first[a], last[a]);
        const double d = ray.direction[a];
        step[a] = d > 0.0 ? 1 : -1;
        next[a] = d > 0.0   ? (double(cell[a] + 1) - ray.origin[a]) / d
                  : d < 0.0 ? (double(cell[a]) - ray.origin[a]) / d
                            : std::numeric_limits<double>::infinity();
    }
    double t = ray.tMin, sum = 0.0;
    uint64_t count = 0;
    Cell values;
    for (;;) {
        const int a = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
        const double tb = std::min(next[a], ray.tMax);
        if (tb > t) {
            values.load(density, cell[0], cell[1], cell[2]);
            const glm::dvec3 corner{double(cell[0]), double(cell[1]), double(cell[2])};
            sum += segmentIntegral<Cell, Nodes, Depth>(values, ray, corner, t, tb);
            ++count;
        }
        if (next[a] >= ray.tMax) break;
        t = tb;
        cell[a] += step[a];
        if (cell[a] < first[a] || cell[a] > last[a]) break;
        // Recomputed, not accumulated, so that long rays do not drift off the grid.
        next[a] = (double(step[a] > 0 ? cell[a] + 1 : cell[a]) - ray.origin[a]) / ray.direction[a];
    }
    *segments += count;
    return sum;
}

template <class Cell>
double walkCells(const ReconstructedDensity& density, const CellRay& ray, uint64_t* segments) {
    return ray.depthWeighted ? walk<Cell, Cell::kDepthNodes, true>(density, ray, segments)
                             : walk<Cell, Cell::kNodes, false>(density, ray, segments);
}

}  // namespace

double integrateRay(const ReconstructedDensity& density, const CellRay& ray, uint64_t* segments) {
    switch (density.kernel()) {
        case KernelType::Box:
            return walkCells<BoxCell>(density, ray, segments);
        case KernelType::Tent:
            return walkCells<TentCell>(density, ray, segments);
        case KernelType::BSpline:
            return walkCells<BSplineCell>(density, ray, segments);
    }
    return 0.0;
}

}  // namespace mcvr
