#include "core/shading/normal_encoding.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace mcvr {
namespace {

// Sign with sign(0) = +1, the same on both sides of the map, so that the
// lower hemisphere's fold sends every point of an axis one way.
double signNotZero(double v) {
    return v < 0.0 ? -1.0 : 1.0;
}

// The octahedral map of a direction (of any length): project onto |x| + |y| + |z| = 1 and
// fold the lower half (z < 0) over the diagonals of the square.
glm::dvec2 toSquare(const glm::dvec3& n) {
    const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    glm::dvec2 p(n.x / l1, n.y / l1);
    if (n.z < 0.0)
        p = {(1.0 - std::abs(p.y)) * signNotZero(p.x), (1.0 - std::abs(p.x)) * signNotZero(p.y)};
    return p;
}

double codeValue(int c) {
    return c / 127.0 - 1.0;
}

// The point of the octahedron |x| + |y| + |z| = 1 over (x, y), unfolded
// back below z = 0.
glm::dvec3 unfold(double x, double y) {
    const double z = 1.0 - std::abs(x) - std::abs(y);
    if (z < 0.0) {
        const double fx = (1.0 - std::abs(y)) * signNotZero(x);
        y = (1.0 - std::abs(x)) * signNotZero(y);
        x = fx;
    }
    return {x, y, z};
}

}  // namespace

uint16_t encodeOct16(const glm::dvec3& n) {
    // Both the map and the comparison below are invariant to the length of
    // n, so it is never normalized.
    const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    if (!(l1 > 0.0) || !std::isfinite(l1)) return kNoNormal;
    const glm::dvec2 p = toSquare(n);
    // Rounding each coordinate on its own is not the nearest direction:
    // the map stretches unevenly, so try the four codes around p and keep
    // the largest cosine, dot(c, n) / |c| for the unnormalized decode c.
    // All four lie within a degree or so of n, so their dots are positive
    // and comparing dot^2 / |c|^2 needs no square root.
    const int x0 = std::clamp(int(std::floor((p.x + 1.0) * 127.0)), 0, kOctMaxCode - 1);
    const int y0 = std::clamp(int(std::floor((p.y + 1.0) * 127.0)), 0, kOctMaxCode - 1);
    uint16_t best = kNoNormal;
    double bestDot = -1.0, bestLength2 = 1.0;
    for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
            const glm::dvec3 c = unfold(codeValue(x0 + dx), codeValue(y0 + dy));
            const double d = glm::dot(c, n), length2 = glm::dot(c, c);
            const bool better =
                d > 0.0 && (bestDot <= 0.0 || d * d * bestLength2 > bestDot * bestDot * length2);
            if (better || best == kNoNormal) {
                best = static_cast<uint16_t>((x0 + dx) | ((y0 + dy) << 8));
                bestDot = d;
                bestLength2 = length2;
            }
        }
    return best;
}

std::optional<glm::dvec3> decodeOct16(uint16_t code) {
    const int cx = code & 0xFF, cy = code >> 8;
    if (cx > kOctMaxCode || cy > kOctMaxCode) return std::nullopt;
    return glm::normalize(unfold(codeValue(cx), codeValue(cy)));
}

}  // namespace mcvr
