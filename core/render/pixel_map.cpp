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
    const double w = camera.size().width, h = camera.size().height;
    PixelMap map;
    map.perspective = camera.perspective();
    if (!map.perspective) {
        // x = dot(w, r) / p + W / 2,  y = H / 2 - dot(w, u) / p.
        const double inv = 1.0 / camera.pixelSize();
        const glm::dvec3 origin(0.0);
        const auto r = toWorld.row(camera.right(), origin);
        const auto u = toWorld.row(camera.up(), origin);
        setRow(map, 0, r, inv, u, 0.0, 0.5 * w);
        setRow(map, 1, r, 0.0, u, -inv, 0.5 * h);
        map.m[11] = 1.0;
        return map;
    }
    // With d = w - eye and z = dot(d, f): x = W/2 + k dot(d, r) / z and
    // y = H/2 - k dot(d, u) / z, k = H / (2 tan): homogeneous rows over z.
    const double k = 0.5 * h / camera.tanHalfFov();
    const auto r = toWorld.row(camera.right(), camera.eye());
    const auto u = toWorld.row(camera.up(), camera.eye());
    const auto f = toWorld.row(camera.forward(), camera.eye());
    setRow(map, 0, f, 0.5 * w, r, k, 0.0);
    setRow(map, 1, f, 0.5 * h, u, -k, 0.0);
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
