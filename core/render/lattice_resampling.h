#pragma once
// Pixel means of a smooth image from its values on a coarser lattice: the
// values at every step-th pixel corner, interpolated by cubic Lagrange
// polynomials (four lattice points an axis, so cubics are reproduced and the
// error falls as step^4 where the image is smooth), and the interpolant
// integrated over each pixel's square rather than read at its centre, as the
// image contract defines a pixel's value.

#include <functional>
#include <vector>

#include "core/render/view.h"

namespace mcvr {

/// The lattice of pixel corners (step * (i - 1), step * (j - 1)) that covers
/// an image of `size`, with the extra point before and the two after that
/// the cubic taps reach; values x fastest.
struct PixelLattice {
    int step = 1;
    int columns = 0, rows = 0;
    std::vector<double> values;

    /// A lattice of zeros for `size`; throws ArgumentError for step < 1.
    PixelLattice(ImageSize size, int step);
    /// Pixel coordinates of point (i, j).
    double x(int i) const { return double(step) * (i - 1); }
    double y(int j) const { return double(step) * (j - 1); }
    double& at(int i, int j) { return values[size_t(j) * size_t(columns) + size_t(i)]; }
    double at(int i, int j) const { return values[size_t(j) * size_t(columns) + size_t(i)]; }
};

/// Fills every point of `lattice` with value(x, y), a few rows at a time to
/// whichever worker is free: rows through the middle of a volume cost more,
/// and on a shared machine one core may be slower than the other.
void fillLattice(PixelLattice& lattice, const std::function<double(double x, double y)>& value);

/// W * H pixel means of the lattice's interpolant, row 0 at the top.
std::vector<double> latticePixelMeans(const PixelLattice& lattice, ImageSize size);

}  // namespace mcvr
