#pragma once
// The whole way from a stored position to a continuous pixel coordinate
// (unorm16 decode or float voxel index, indexToWorld, camera projection) folded
// into one affine map, or one projective map for perspective. The renderer's
// inner loop then costs a handful of multiply-adds per sample.

#include <array>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "core/cloud/cloud_header.h"
#include "core/render/camera.h"

namespace mcvr {

/// Rows of a 3x4 matrix M acting on stored coordinates q = (q0, q1, q2, 1):
/// orthographic: (x, y) = (row 0, row 1) . q; perspective: (X, Y, Z) = M q,
/// the point is kept when Z > nearDepth and (x, y) = (X / Z, Y / Z).
struct PixelMap {
    std::array<double, 12> m{};
    bool perspective = false;
    double nearDepth = 0.0;

    /// The map for positions stored with `encoding` (over header.frame for
    /// UNorm16) of the volume header.volume, seen by `camera`.
    static PixelMap forPositions(const CloudHeader& header, PositionEncoding encoding,
                                 const Camera& camera);

    /// Continuous pixel coordinates of stored coordinates q; NaN when a
    /// perspective map drops the point. Slow path, for tests and tools.
    glm::dvec2 apply(const glm::dvec3& q) const;
};

}  // namespace mcvr
