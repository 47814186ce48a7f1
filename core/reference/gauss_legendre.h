#pragma once
// Gauss-Legendre quadrature on [0, 1] of any order, for the reference
// integrators that integrate smooth pieces (a pixel's square, a kernel's
// piece along an axis) to far below a gray level with few nodes.

#include <vector>

namespace mcvr {

/// Nodes x and weights w on [0, 1]; n nodes integrate polynomials of
/// degree 2n - 1 exactly, and the weights sum to 1.
struct QuadratureRule {
    std::vector<double> x, w;
};

/// The n-point rule, n >= 1 (asserted).
QuadratureRule gaussLegendre(int n);

}  // namespace mcvr
