#pragma once
// Separable reconstruction kernels h of CONVENTIONS.md: non-negative, unit
// integral per axis, in voxel units. Each kernel is the n-fold convolution of
// the unit box (n = 1 box, 2 tent, 4 cubic B-spline), which gives both its
// closed-form CDF and the cheapest exact way to draw an offset from it: the
// sum of n uniform numbers, shifted by n/2.

#include <string>

namespace mcvr {

enum class KernelType { Box, Tent, BSpline };

/// Name as used on command lines and in cloud headers: box, tent, bspline.
std::string kernelName(KernelType k);
/// Parses a kernel name; throws ArgumentError listing the accepted names.
KernelType parseKernel(const std::string& name);

/// Half-width of the kernel's support in voxels (0.5, 1, 2).
double kernelRadius(KernelType k);
/// Number of box convolutions (1, 2, 4): uniforms needed per axis offset.
int kernelOrder(KernelType k);

/// h(t): the 1-D kernel at offset t voxels.
double kernelPdf(KernelType k, double t);
/// H(t) = integral of h from -infinity to t.
double kernelCdf(KernelType k, double t);

/// Offset drawn from h given kernelOrder(k) uniforms u[0..order) in [0, 1).
inline double kernelOffset(KernelType k, const double* u) {
    switch (k) {
        case KernelType::Box: return u[0] - 0.5;
        case KernelType::Tent: return u[0] + u[1] - 1.0;
        case KernelType::BSpline: return u[0] + u[1] + u[2] + u[3] - 2.0;
    }
    return 0.0;
}

}  // namespace mcvr
