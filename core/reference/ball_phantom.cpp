#include "core/reference/ball_phantom.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "core/reference/gauss_legendre.h"
#include "core/sampling/counter_rng.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {
namespace {

bool finite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// The largest density of the positive ball `host` over the extent of `hole`
/// is reached at the hole's far side: the host's profile falls with distance.
double hostFloor(const Ball& host, const Ball& hole) {
    const double far = glm::length(hole.centre - host.centre) + hole.radius;
    if (far > host.radius) return -1.0;
    return host.peak * (1.0 - (far * far) / (host.radius * host.radius));
}

void checkHole(const std::vector<Ball>& balls, size_t h) {
    const Ball& hole = balls[h];
    bool hosted = false;
    for (size_t i = 0; i < balls.size(); ++i) {
        if (i == h) continue;
        const Ball& other = balls[i];
        if (other.peak < 0 && glm::length(other.centre - hole.centre) < other.radius + hole.radius)
            throw ArgumentError("ball " + std::to_string(h) + " and ball " + std::to_string(i) +
                                ": holes (negative peaks) may not overlap");
        if (other.peak > 0 && hostFloor(other, hole) >= -hole.peak) hosted = true;
    }
    if (!hosted)
        throw ArgumentError("ball " + std::to_string(h) +
                            ": a hole (negative peak) must lie inside one positive ball that "
                            "stays at least as dense as the hole is deep over all of it");
}

/// A point drawn uniformly in the ball of radius r about the origin, from
/// stream s of the counter `k` and the ones after it (rejection from the cube).
glm::dvec3 uniformInBall(const CounterRng& rng, uint64_t& k, double r) {
    for (;;) {
        const glm::dvec3 p{2.0 * rng.uniform(k, 0) - 1.0, 2.0 * rng.uniform(k, 1) - 1.0,
                           2.0 * rng.uniform(k, 2) - 1.0};
        ++k;
        if (glm::dot(p, p) <= 1.0) return p * r;
    }
}

/// The largest density at the voxel centres of a grid of `n`^3 points over
/// the cube [-half, half]^3.
double gridMax(const BallPhantom& phantom, double half, int n) {
    double best = 0.0;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const glm::dvec3 p =
                    (glm::dvec3(x, y, z) + 0.5) * (2.0 * half / n) - glm::dvec3(half);
                best = std::max(best, phantom.density(p));
            }
    return best;
}

}  // namespace

BallPhantom::BallPhantom(std::vector<Ball> balls) : balls_(std::move(balls)) {
    for (size_t i = 0; i < balls_.size(); ++i) {
        const Ball& b = balls_[i];
        if (!finite(b.centre) || !std::isfinite(b.peak) || !(b.radius > 0) ||
            !std::isfinite(b.radius))
            throw ArgumentError("ball " + std::to_string(i) +
                                ": expected a finite centre and peak and a positive radius");
    }
    for (size_t i = 0; i < balls_.size(); ++i)
        if (balls_[i].peak < 0) checkHole(balls_, i);
}

BallPhantom BallPhantom::textured(int64_t voxels, uint64_t seed, double maxDensity) {
    if (voxels < 8) throw ArgumentError("a textured phantom needs at least 8 voxels a side");
    const double n = double(voxels), big = 0.45 * n;
    const CounterRng rng(seed);
    uint64_t k = 0;
    std::vector<Ball> balls{{glm::dvec3(0.0), big, 1.0}};
    for (int i = 0; i < 24; ++i) {
        const double r = n * (0.04 + 0.08 * rng.uniform(k, 3));
        const double peak = 0.3 + 0.5 * rng.uniform(k, 4);
        balls.push_back({uniformInBall(rng, k, 0.46 * n - r), r, peak});
    }
    for (int placed = 0; placed < 8;) {
        const double r = n * (0.04 + 0.06 * rng.uniform(k, 3));
        const double depth = 0.3 + 0.3 * rng.uniform(k, 4);
        Ball hole{uniformInBall(rng, k, 0.3 * n), r, 0.0};
        hole.peak = -depth * hostFloor(balls[0], hole);
        const bool overlaps = std::any_of(balls.begin(), balls.end(), [&](const Ball& b) {
            return b.peak < 0 && glm::length(b.centre - hole.centre) < b.radius + hole.radius;
        });
        if (overlaps || hole.peak >= 0) continue;
        balls.push_back(hole);
        ++placed;
    }
    const double scale = 0.8 * maxDensity / gridMax(BallPhantom(balls), 0.5 * n, 128);
    for (Ball& b : balls) b.peak *= scale;
    return BallPhantom(std::move(balls));
}

double BallPhantom::density(const glm::dvec3& world) const {
    double sum = 0.0;
    for (const Ball& b : balls_) {
        const glm::dvec3 d = world - b.centre;
        const double q = glm::dot(d, d) / (b.radius * b.radius);
        if (q < 1.0) sum += b.peak * (1.0 - q);
    }
    return sum;
}

double BallPhantom::mass() const {
    double sum = 0.0;
    for (const Ball& b : balls_) sum += b.peak * b.radius * b.radius * b.radius;
    return sum * (8.0 / 15.0) * std::numbers::pi;
}

void BallPhantom::sampleSlice(const VolumeInfo& volume, int64_t z, std::span<float> out) const {
    const int64_t nx = volume.dims[0], ny = volume.dims[1];
    std::fill(out.begin(), out.end(), 0.0f);
    const glm::dvec3 s = volume.spacing, c = 0.5 * volume.extent();
    const double wz = (double(z) + 0.5) * s.z - c.z;
    for (const Ball& b : balls_) {
        const double r2 = b.radius * b.radius, dz = wz - b.centre.z;
        if (dz * dz >= r2) continue;
        const int64_t y0 =
            std::max<int64_t>(0, int64_t(std::ceil((b.centre.y - b.radius + c.y) / s.y - 0.5)));
        const int64_t y1 = std::min<int64_t>(
            ny - 1, int64_t(std::floor((b.centre.y + b.radius + c.y) / s.y - 0.5)));
        for (int64_t y = y0; y <= y1; ++y) {
            const double dy = (double(y) + 0.5) * s.y - c.y - b.centre.y;
            const double rest = r2 - dy * dy - dz * dz;
            if (rest <= 0) continue;
            const double w = std::sqrt(rest);
            const int64_t x0 =
                std::max<int64_t>(0, int64_t(std::ceil((b.centre.x - w + c.x) / s.x - 0.5)));
            const int64_t x1 =
                std::min<int64_t>(nx - 1, int64_t(std::floor((b.centre.x + w + c.x) / s.x - 0.5)));
            float* row = out.data() + y * nx;
            for (int64_t x = x0; x <= x1; ++x) {
                const double dx = (double(x) + 0.5) * s.x - c.x - b.centre.x;
                row[x] += float(b.peak * (1.0 - (dx * dx + dy * dy + dz * dz) / r2));
            }
        }
    }
}

std::vector<double> BallPhantom::image(const Camera& camera, int nodes) const {
    if (camera.perspective())
        throw ArgumentError("the ball phantom's closed form is for orthographic views only");
    if (nodes < 1) throw ArgumentError("Gauss-Legendre nodes per pixel side: expected at least 1");
    const ImageSize size = camera.size();
    const QuadratureRule rule = gaussLegendre(nodes);
    const double ps = camera.pixelSize(), total = mass();
    std::vector<double> image(size_t(size.width) * size_t(size.height), 0.0);
    if (total == 0.0) return image;
    parallelFor(0, size.height, 1, [&](int, int64_t begin, int64_t end) {
        for (int64_t v = begin; v < end; ++v)
            for (const Ball& b : balls_) {
                const glm::dvec2 pc = camera.project(b.centre);
                const double rp = b.radius / ps, r2 = b.radius * b.radius;
                if (double(v) + 1.0 <= pc.y - rp || double(v) >= pc.y + rp) continue;
                const int64_t u0 = std::max<int64_t>(0, int64_t(std::floor(pc.x - rp)));
                const int64_t u1 =
                    std::min<int64_t>(size.width - 1, int64_t(std::floor(pc.x + rp)));
                for (int64_t u = u0; u <= u1; ++u) {
                    double sum = 0.0;
                    for (size_t j = 0; j < rule.x.size(); ++j)
                        for (size_t i = 0; i < rule.x.size(); ++i) {
                            const double dx = (double(u) + rule.x[i] - pc.x) * ps;
                            const double dy = (double(v) + rule.x[j] - pc.y) * ps;
                            const double l2 = r2 - dx * dx - dy * dy;
                            if (l2 > 0) sum += rule.w[i] * rule.w[j] * l2 * std::sqrt(l2);
                        }
                    image[size_t(v) * size_t(size.width) + size_t(u)] +=
                        sum * (4.0 / 3.0) * b.peak / r2 * ps * ps / total;
                }
            }
    });
    return image;
}

nlohmann::json BallPhantom::toJson() const {
    nlohmann::json balls = nlohmann::json::array();
    for (const Ball& b : balls_)
        balls.push_back({{"centre", {b.centre.x, b.centre.y, b.centre.z}},
                         {"radius", b.radius},
                         {"peak", b.peak}});
    return {{"balls", balls}};
}

BallPhantom BallPhantom::fromJson(const nlohmann::json& json) {
    if (!json.is_object() || !json.contains("balls") || !json["balls"].is_array())
        throw ArgumentError("a ball phantom is a JSON object with a \"balls\" array");
    std::vector<Ball> balls;
    for (const nlohmann::json& b : json["balls"]) {
        const bool ok = b.is_object() && b.contains("centre") && b["centre"].is_array() &&
                        b["centre"].size() == 3 && b.contains("radius") &&
                        b["radius"].is_number() && b.contains("peak") && b["peak"].is_number() &&
                        std::all_of(b["centre"].begin(), b["centre"].end(),
                                    [](const nlohmann::json& c) { return c.is_number(); });
        if (!ok)
            throw ArgumentError("ball " + std::to_string(balls.size()) +
                                ": expected {\"centre\": [x, y, z], \"radius\": r, \"peak\": a}");
        balls.push_back({{b["centre"][0].get<double>(), b["centre"][1].get<double>(),
                          b["centre"][2].get<double>()},
                         b["radius"].get<double>(),
                         b["peak"].get<double>()});
    }
    return BallPhantom(std::move(balls));
}

}  // namespace mcvr
