#include "core/cloud/position_grid.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/util/error.h"

namespace mcvr {
namespace {

constexpr double kMinPrecision = 0x1.0p-16, kMaxPrecision = 0x1.0p16;
// 65535 / 65536: a unorm16 frame spans 65535 of its 65536 steps.
constexpr double kUnormSpan = 1.0 - 0x1.0p-16;

bool isPowerOfTwo(double p) {
    int exponent = 0;
    return std::isfinite(p) && p > 0 && std::frexp(p, &exponent) == 0.5;
}

std::string shown(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

const char* axisName(int a) {
    return a == 0 ? "x" : a == 1 ? "y" : "z";
}

// Cells on an axis of `extent` voxels, as a double so that absurd
// precisions cannot overflow.
double cellCount(double extent, double precision) {
    return std::max(1.0, std::ceil(extent / precision));
}

int bitsFor(double cells) {
    return cells <= 1 ? 0 : int(std::bit_width(uint64_t(cells) - 1));
}

// B_a of a unorm16 cell frame, or -1 when the axis is not one.
int unormAxisBits(double extent, double precision) {
    const int bits = bitsFor(std::round(extent / kUnormSpan / precision));
    const double expected = std::ldexp(precision, bits) * kUnormSpan;
    return std::abs(extent - expected) <= 1e-12 * expected ? bits : -1;
}

std::string axisProblem(const CloudHeader& h, int a) {
    const double p = h.precision, extent = h.frame.hi[a] - h.frame.lo[a];
    if (!(h.frame.lo[a] < h.frame.hi[a]) || !std::isfinite(extent))
        return "the frame is empty or not finite on the " + std::string(axisName(a)) + " axis";
    if (cellCount(extent, p) > double(1u << kMortonAxisBits))
        return "precision " + shown(p) + " voxels cuts the " + axisName(a) + " axis (" +
               shown(extent) + " voxels) into more than 2^21 cells; use a coarser precision";
    if (h.positions == PositionEncoding::UNorm16) {
        const int bits = unormAxisBits(extent, p);
        if (bits > 16)
            return "precision " + shown(p) +
                   " voxels is finer than 16-bit positions resolve on the " + axisName(a) +
                   " axis (" + shown(extent) +
                   " voxels); use a coarser precision or float32 positions";
        if (bits < 0)
            return "the frame's " + std::string(axisName(a)) + " axis spans " + shown(extent) +
                   " voxels, not 2^B cells of " + shown(p) +
                   " voxels in 65535/65536: set-coded unorm16 clouds use cellFrame()";
        return {};
    }
    const double far =
        std::max(std::abs(h.frame.lo[a]), std::abs(h.frame.lo[a] + cellCount(extent, p) * p));
    const double floatStep = far > 0 ? std::ldexp(1.0, std::ilogb(far) - 23) : 0.0;
    if (p < 16 * floatStep)
        return "precision " + shown(p) + " voxels is finer than float32 positions resolve at " +
               shown(far) + " voxels on the " + axisName(a) + " axis; use a coarser precision";
    return {};
}

int checkedAxisBits(const CloudHeader& h) {
    if (const std::string why = PositionGrid::problem(h); !why.empty()) throw CloudError(why);
    int bits = 0;
    for (int a = 0; a < 3; ++a)
        bits = std::max(bits, bitsFor(cellCount(h.frame.hi[a] - h.frame.lo[a],
                                                h.positions == PositionEncoding::UNorm16
                                                    ? h.precision * kUnormSpan
                                                    : h.precision)));
    return bits;
}

}  // namespace

PositionFrame cellFrame(const PositionFrame& support, double precision) {
    PositionFrame f = support;
    // Cells of p * 65535 / 65536 voxels tile 65535 steps; enough of them
    // cover the whole support, up to its far edge.
    for (int a = 0; a < 3; ++a) {
        const int bits = bitsFor(cellCount(support.hi[a] - support.lo[a], precision * kUnormSpan));
        f.hi[a] = support.lo[a] + std::ldexp(precision, bits) * kUnormSpan;
    }
    return f;
}

std::string PositionGrid::problem(const CloudHeader& h) {
    const double p = h.precision;
    if (!isPowerOfTwo(p) || p < kMinPrecision || p > kMaxPrecision)
        return "precision " + shown(p) +
               " voxels is not a power of two from 2^-16 to 2^16 (such as 1/4 or 1/8)";
    for (int a = 0; a < 3; ++a)
        if (std::string why = axisProblem(h, a); !why.empty()) return why;
    return {};
}

PositionGrid::PositionGrid(const CloudHeader& h)
    : encoding_(h.positions),
      lo_(h.frame.lo),
      precision_(h.precision),
      axisBits_(checkedAxisBits(h)),
      morton_(axisBits_) {
    for (int a = 0; a < 3; ++a) {
        const double extent = h.frame.hi[a] - h.frame.lo[a];
        if (encoding_ == PositionEncoding::UNorm16) {
            const int bits = unormAxisBits(extent, precision_);
            const int shift = 16 - bits;
            cells_[size_t(a)] = 1u << bits;
            shift_[size_t(a)] = uint32_t(shift);
            for (uint32_t j = 0; j < 256; ++j)
                slices_[size_t(a)][j] =
                    uint16_t(shift >= 8 ? j << (shift - 8) | (shift > 8 ? 1u << (shift - 9) : 0u)
                                        : j >> (8 - shift));
        } else {
            cells_[size_t(a)] = uint32_t(cellCount(extent, precision_));
        }
    }
    // Unorm16 grids have 2^B_a cells: bits B_a and up of axis a are outside.
    // Float32 grids also have partial powers of two, checked cell by cell.
    if (encoding_ == PositionEncoding::UNorm16)
        for (int a = 0; a < 3; ++a)
            for (int level = std::countr_zero(cells_[size_t(a)]); level < axisBits_; ++level)
                outsideBits_ |= uint64_t(1) << (3 * level + a);
}

uint32_t PositionGrid::floatCell(int axis, float u) const {
    const double t = (double(u) - lo_[axis]) / precision_;
    const uint32_t n = cells_[size_t(axis)];
    if (!(t >= 0.0)) return 0;  // also NaN
    return t >= double(n) ? n - 1 : uint32_t(t);
}

uint64_t PositionGrid::codeOf(const float* u) const {
    return mortonEncode(floatCell(0, u[0]), floatCell(1, u[1]), floatCell(2, u[2]));
}

void PositionGrid::place(const std::array<uint32_t, 3>& c, uint32_t j, float* u) const {
    constexpr float down = -std::numeric_limits<float>::infinity();
    constexpr float up = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a) {
        const uint32_t cell = std::min(c[size_t(a)], cells_[size_t(a)] - 1);
        const double offset = (double((j >> (8 * a)) & 255) + 0.5) / 256.0;
        // Rounding to float may cross the cell's edge; the grid's float
        // resolution (problem()) keeps the walk back to a few steps.
        float f = static_cast<float>(lo_[a] + (double(cell) + offset) * precision_);
        while (floatCell(a, f) > cell) f = std::nextafter(f, down);
        while (floatCell(a, f) < cell) f = std::nextafter(f, up);
        u[a] = f;
    }
}

}  // namespace mcvr
