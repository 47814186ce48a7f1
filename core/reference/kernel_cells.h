#pragma once
// The reconstruction inside one unit cell of cell coordinates
// (ReconstructedDensity), where each kernel is a single polynomial per axis:
// the samples a cell depends on are loaded once, then f is evaluated at any
// fractional position in the cell. Used by the ray integrators.

#include <cstdint>

#include <glm/vec3.hpp>

#include "core/reference/reconstructed_density.h"

namespace mcvr {

/// The box kernel: f is the voxel's value throughout its cell.
struct BoxCell {
    /// Gauss-Legendre nodes that integrate f exactly along a line, and f t^2.
    static constexpr int kNodes = 1, kDepthNodes = 2;
    double value = 0.0;
    void load(const ReconstructedDensity& d, int64_t i, int64_t j, int64_t k) {
        value = d.at(i, j, k);
    }
    double operator()(const glm::dvec3&) const { return value; }
};

/// The tent kernel: trilinear between the cell's eight corner samples.
struct TentCell {
    static constexpr int kNodes = 2, kDepthNodes = 3;
    double c[8];
    void load(const ReconstructedDensity& d, int64_t i, int64_t j, int64_t k) {
        const float* p = d.pointer(i, j, k);
        const int64_t sy = d.strideY(), sz = d.strideZ();
        c[0] = p[0], c[1] = p[1], c[2] = p[sy], c[3] = p[sy + 1];
        c[4] = p[sz], c[5] = p[sz + 1], c[6] = p[sz + sy], c[7] = p[sz + sy + 1];
    }
    double operator()(const glm::dvec3& f) const {
        const double x00 = c[0] + f.x * (c[1] - c[0]), x10 = c[2] + f.x * (c[3] - c[2]);
        const double x01 = c[4] + f.x * (c[5] - c[4]), x11 = c[6] + f.x * (c[7] - c[6]);
        const double y0 = x00 + f.y * (x10 - x00), y1 = x01 + f.y * (x11 - x01);
        return y0 + f.z * (y1 - y0);
    }
};

/// The cubic B-spline: the 4 x 4 x 4 samples around the cell, weighted by
/// the four cubic pieces of the kernel at the fractional position.
struct BSplineCell {
    static constexpr int kNodes = 5, kDepthNodes = 6;
    double c[64];
    void load(const ReconstructedDensity& d, int64_t i, int64_t j, int64_t k) {
        for (int z = 0; z < 4; ++z)
            for (int y = 0; y < 4; ++y) {
                const float* p = d.pointer(i - 1, j - 1 + y, k - 1 + z);
                for (int x = 0; x < 4; ++x) c[(z * 4 + y) * 4 + x] = p[x];
            }
    }
    static void weights(double t, double w[4]) {
        const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
        w[0] = s * s * s / 6.0;
        w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
        w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
        w[3] = t3 / 6.0;
    }
    double operator()(const glm::dvec3& f) const {
        double wx[4], wy[4], wz[4];
        weights(f.x, wx);
        weights(f.y, wy);
        weights(f.z, wz);
        double sum = 0.0;
        for (int z = 0; z < 4; ++z)
            for (int y = 0; y < 4; ++y) {
                const double* row = &c[(z * 4 + y) * 4];
                const double r = row[0] * wx[0] + row[1] * wx[1] + row[2] * wx[2] + row[3] * wx[3];
                sum += r * wy[y] * wz[z];
            }
        return sum;
    }
};

}  // namespace mcvr
