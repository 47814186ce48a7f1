#pragma once
// The continuous density f(x) = sum f_ijk h((x - p_ijk) / s) of CONVENTIONS.md,
// held as a zero-padded copy of the samples so that the ray integrators can
// evaluate it anywhere inside the kernel's support without bounds checks.

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "core/sampling/kernel.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// A volume's samples and a kernel, seen in "cell coordinates": voxel-index
/// coordinates shifted so that the kernel's pieces (where it is one
/// polynomial) are the unit cells between integers. The tent and the B-spline
/// break at voxel centres (shift 0), the box halfway between them (shift 1/2).
class ReconstructedDensity {
  public:
    /// Zeros this wide surround the samples: the B-spline reaches two voxels
    /// past its cell, one more than the support box.
    static constexpr int kPad = 3;

    /// Copies the samples. Throws VolumeError naming the voxel for a negative
    /// or non-finite sample, and when every sample is 0 (nothing to render).
    ReconstructedDensity(const InMemoryVolume& volume, KernelType kernel);

    const VolumeInfo& info() const { return info_; }
    KernelType kernel() const { return kernel_; }
    /// Integral of f over all space: sum f_ijk * sx sy sz.
    double totalMass() const { return totalMass_; }
    /// Offset from voxel-index to cell coordinates (0 or 1/2).
    double cellShift() const { return shift_; }
    /// Cell coordinates of a world point.
    glm::dvec3 toCell(const glm::dvec3& world) const;
    /// Cell coordinates per unit of a world direction (1 / spacing per axis).
    glm::dvec3 cellPerWorld() const { return 1.0 / info_.spacing; }
    /// The box, in cell coordinates, outside which f is 0: [lo, hi) per axis.
    const glm::dvec3& supportLo() const { return lo_; }
    const glm::dvec3& supportHi() const { return hi_; }

    /// Sample (i, j, k) of the padded grid, where i, j, k may reach kPad
    /// outside the volume (those are 0).
    float at(int64_t i, int64_t j, int64_t k) const { return *pointer(i, j, k); }
    /// Pointer to sample (i, j, k) and the strides to step along y and z from it.
    const float* pointer(int64_t i, int64_t j, int64_t k) const {
        return &padded_[size_t(((k + kPad) * stride_[1] + j + kPad) * stride_[0] + i + kPad)];
    }
    int64_t strideY() const { return stride_[0]; }
    int64_t strideZ() const { return stride_[0] * stride_[1]; }

    /// f at a point in cell coordinates (slow path for tests and tools).
    double density(const glm::dvec3& cell) const;

  private:
    VolumeInfo info_;
    KernelType kernel_;
    double shift_;
    double totalMass_ = 0.0;
    glm::dvec3 lo_, hi_;
    std::array<int64_t, 2> stride_{};
    std::vector<float> padded_;
};

}  // namespace mcvr
