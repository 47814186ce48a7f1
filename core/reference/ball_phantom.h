#pragma once
// An analytic density whose X-ray image has a closed form at any resolution:
// a sum of balls with paraboloid profiles, rho(x) = a (1 - r^2 / R^2) inside
// radius R of the centre. Along a line at distance b from the centre the
// integral is (4/3) a (R^2 - b^2)^(3/2) / R^2 and the ball's mass is
// (8/15) pi a R^3, so the exact orthographic image of a volume sampled from
// it costs the same at 64^3 and at 2048^3. Sampled at the voxel centres it is
// the test volume of the large-volume benchmark: the tent reconstruction of
// those samples differs from rho by O(h^2) in the voxel size h, which is what
// lets an image of a many-GiB volume be checked against its exact value.

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "core/render/camera.h"
#include "core/volume/volume_info.h"

namespace mcvr {

/// One term of the sum: centre and radius in world units (millimetres), and
/// the density at the centre. A negative peak is a hole, which must lie
/// inside a positive ball that stays denser than it (see BallPhantom).
struct Ball {
    glm::dvec3 centre{0.0};
    double radius = 1.0;
    double peak = 1.0;
};

class BallPhantom {
  public:
    /// Throws ArgumentError for a radius that is not positive, a non-finite
    /// value, or a hole that could make the density negative: each hole must
    /// lie inside one positive ball whose density over the hole's extent is at
    /// least the hole's depth, and holes may not overlap each other.
    explicit BallPhantom(std::vector<Ball> balls);

    /// The benchmark's phantom for a cube of `voxels` voxels of unit spacing:
    /// a large ball, lumps and holes at positions drawn from `seed`, scaled so
    /// that the largest density on a 128^3 grid is 0.8 `maxDensity` (a writer
    /// that stores it in integers still checks every voxel).
    static BallPhantom textured(int64_t voxels, uint64_t seed, double maxDensity);

    const std::vector<Ball>& balls() const { return balls_; }

    double density(const glm::dvec3& world) const;
    /// The integral of the density over all space.
    double mass() const;

    /// The samples of slice z of `volume` (density at each voxel centre, x
    /// fastest), added ball by ball over the rows each ball crosses, so that a
    /// slice costs the voxels inside the balls rather than all voxels times
    /// all balls. `out` holds nx * ny values.
    void sampleSlice(const VolumeInfo& volume, int64_t z, std::span<float> out) const;

    /// The exact normalized image I_uv = integral over V_uv of rho / mass(),
    /// W * H values, row 0 at the top. Each pixel's square is integrated by
    /// Gauss-Legendre with `nodes` x `nodes` points; the line integrals are
    /// exact. Orthographic only: throws ArgumentError for a perspective camera.
    std::vector<double> image(const Camera& camera, int nodes = 8) const;

    nlohmann::json toJson() const;
    /// Throws ArgumentError naming the field for a malformed description.
    static BallPhantom fromJson(const nlohmann::json& json);

  private:
    std::vector<Ball> balls_;
};

}  // namespace mcvr
