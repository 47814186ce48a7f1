#include "core/render/lattice_resampling.h"

#include <array>
#include <cmath>
#include <string>

#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

/// The Lagrange basis on the nodes -1, 0, 1, 2 at t.
std::array<double, 4> cubicBasis(double t) {
    return {-t * (t - 1.0) * (t - 2.0) / 6.0, (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
            -(t + 1.0) * t * (t - 2.0) / 2.0, (t + 1.0) * t * (t - 1.0) / 6.0};
}

/// The basis averaged over the pixel at `phase` (0 ... step - 1) of an
/// interval: two Gauss-Legendre nodes integrate the cubics exactly.
std::array<double, 4> pixelWeights(int phase, int step) {
    const double mid = (phase + 0.5) / step, half = 0.5 / step / std::sqrt(3.0);
    const std::array<double, 4> a = cubicBasis(mid - half), b = cubicBasis(mid + half);
    std::array<double, 4> w{};
    for (size_t k = 0; k < 4; ++k) w[k] = 0.5 * (a[k] + b[k]);
    return w;
}

/// Per pixel column (or row) of an image side: its interval's first tap and
/// its four weights.
struct Taps {
    std::vector<int> first;
    std::vector<std::array<double, 4>> weights;
};

Taps tapsFor(int pixels, int step) {
    std::vector<std::array<double, 4>> phases;
    for (int p = 0; p < step; ++p) phases.push_back(pixelWeights(p, step));
    Taps taps;
    for (int u = 0; u < pixels; ++u) {
        taps.first.push_back(u / step);
        taps.weights.push_back(phases[size_t(u % step)]);
    }
    return taps;
}

}  // namespace

PixelLattice::PixelLattice(ImageSize size, int step_) : step(step_) {
    if (step < 1) throw ArgumentError("lattice step " + std::to_string(step) + "; expected >= 1");
    columns = (size.width + step - 1) / step + 3;
    rows = (size.height + step - 1) / step + 3;
    values.assign(size_t(columns) * size_t(rows), 0.0);
}

void fillLattice(PixelLattice& lattice, const std::function<double(double x, double y)>& value) {
    parallelForBalanced(0, lattice.rows, 2, [&](int, int64_t begin, int64_t end) {
        for (int64_t j = begin; j < end; ++j)
            for (int i = 0; i < lattice.columns; ++i)
                lattice.at(i, int(j)) = value(lattice.x(i), lattice.y(int(j)));
    });
}

std::vector<double> latticePixelMeans(const PixelLattice& lattice, ImageSize size) {
    const Taps across = tapsFor(size.width, lattice.step),
               down = tapsFor(size.height, lattice.step);
    const size_t width = size_t(size.width);
    // Each lattice row interpolated across to every pixel column first.
    std::vector<double> rows(size_t(lattice.rows) * width);
    parallelFor(0, lattice.rows, 8, [&](int, int64_t begin, int64_t end) {
        for (int64_t j = begin; j < end; ++j)
            for (size_t u = 0; u < width; ++u) {
                const double* v =
                    &lattice.values[size_t(j) * size_t(lattice.columns) + size_t(across.first[u])];
                const std::array<double, 4>& w = across.weights[u];
                rows[size_t(j) * width + u] = w[0] * v[0] + w[1] * v[1] + w[2] * v[2] + w[3] * v[3];
            }
    });
    std::vector<double> image(size_t(size.pixels()));
    parallelFor(0, size.height, 8, [&](int, int64_t begin, int64_t end) {
        for (int64_t y = begin; y < end; ++y) {
            const double* r = &rows[size_t(down.first[size_t(y)]) * width];
            const std::array<double, 4>& w = down.weights[size_t(y)];
            for (size_t u = 0; u < width; ++u)
                image[size_t(y) * width + u] = w[0] * r[u] + w[1] * r[u + width] +
                                               w[2] * r[u + 2 * width] + w[3] * r[u + 3 * width];
        }
    });
    return image;
}

}  // namespace mcvr
