#include "core/render/pixel_map.h"

#include <limits>

#include <glm/geometric.hpp>

namespace mcvr {

namespace {

/// World position as an affine function of stored coordinates: w = D q + c.
struct StoredToWorld {
    glm::dvec3 scale;   // diagonal of D
    glm::dvec3 offset;  // c

    StoredToWorld(const CloudHeader& header, PositionEncoding encoding) {
        const VolumeInfo& v = header.volume;
        // A float position is a voxel index itself; a unorm16 one is lo + q (hi - lo) / 65535.
        const bool unorm = encoding == PositionEncoding::UNorm16;
        const glm::dvec3 lo = unorm ? header.frame.lo : glm::dvec3(0.0);
        const glm::dvec3 step =
            unorm ? (header.frame.hi - header.frame.lo) / 65535.0 : glm::dvec3(1.0);
        scale = step * v.spacing;
        offset = v.indexToWorld(lo);
    }

    /// The row (g D, g . (c - origin)) giving dot(w - origin, g) from q.
    std::array<double, 4> row(const glm::dvec3& g, const glm::dvec3& origin) const {
        const glm::dvec3 gd = g * scale;
        return {gd.x, gd.y, gd.z, glm::dot(offset - origin, g)};
    }
};

void setRow(PixelMap& map, int r, const std::array<double, 4>& a, double sa,
            const std::array<double, 4>& b, double sb, double constant) {
    for (int c = 0; c < 4; ++c) map.m[4 * r + c] = sa * a[c] + sb * b[c];
    map.m[4 * r + 3] += constant;
}

}  // namespace

PixelMap PixelMap::forPositions(const CloudHeader& header, PositionEncoding encoding,
                                const Camera& camera) {
    const StoredToWorld toWorld(header, encoding);
    const double h = camera.size().height;
    const glm::dvec2 c = camera.center();  // (W/2, H/2) unless panned
    PixelMap map;
    map.perspective = camera.perspective();
    if (!map.perspective) {
        // x = dot(w, r) / p + cx,  y = cy - dot(w, u) / p.
        const double inv = 1.0 / camera.pixelSize();
        const glm::dvec3 origin(0.0);
        const auto r = toWorld.row(camera.right(), origin);
        const auto u = toWorld.row(camera.up(), origin);
        setRow(map, 0, r, inv, u, 0.0, c.x);
        setRow(map, 1, r, 0.0, u, -inv, c.y);
        map.m[11] = 1.0;
        return map;
    }
    // With d = w - eye and z = dot(d, f): x = cx + k dot(d, r) / z and
    // y = cy - k dot(d, u) / z, k = H / (2 tan): homogeneous rows over z.
    const double k = 0.5 * h / camera.tanHalfFov();
    const auto r = toWorld.row(camera.right(), camera.eye());
    const auto u = toWorld.row(camera.up(), camera.eye());
    const auto f = toWorld.row(camera.forward(), camera.eye());
    setRow(map, 0, f, c.x, r, k, 0.0);
    setRow(map, 1, f, c.y, u, -k, 0.0);
    setRow(map, 2, f, 1.0, r, 0.0, 0.0);
    map.nearDepth = camera.nearDistance();
    return map;
}

glm::dvec2 PixelMap::apply(const glm::dvec3& q) const {
    auto rowDot = [&](int r) {
        return m[4 * r] * q.x + m[4 * r + 1] * q.y + m[4 * r + 2] * q.z + m[4 * r + 3];
    };
    if (!perspective) return {rowDot(0), rowDot(1)};
    const double z = rowDot(2);
    if (!(z > nearDepth)) {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        return {nan, nan};
    }
    return {rowDot(0) / z, rowDot(1) / z};
}

}  // namespace mcvr
