#pragma once
// The cells of set-coded positions (format version 2): cubes of
// header.precision = p voxels from frame.lo on, numbered by their Morton
// code. Encoding keeps a sample's cell and nothing else; decoding puts it
// back at a point of its cell chosen by jitter bits, so that decoded clouds
// are uniform within each cell (no lattice shows in an image) and encoding
// a decoded position gives back its cell exactly.
//
// A sample's jitter is 8 bits j_a per axis: the centres of 256 equal slices
// of its cell, so that the decoded density is the cell's mass spread evenly
// to within 1/512 of a cell.
// Unorm16 positions: the frame is a box of 2^B_a cells on axis a (cellFrame),
// so that cell x holds exactly the s = 16 - B_a bit values q with
// q >> s = x: decoding is q = x << s | (j_a << (s - 8)) | 2^(s - 9) for s > 8
// (j_a for s = 8, j_a >> (8 - s) below), so that every slice, or every
// stored value of a small cell, is equally likely.
// Float32 positions: N_a = ceil((hi - lo) / p) cells on axis a over the
// frame; cell x decodes to lo + (x + (j_a + 1/2) / 256) p, moved by a few
// float steps where rounding would leave the cell.
// Codes interleave B = max B_a bits per axis (B_a = bit_width(N_a - 1) for
// float32); codes of cells outside the grid are invalid.

#include <array>
#include <cstdint>
#include <string>

#include "core/cloud/cloud_header.h"
#include "core/cloud/morton_code.h"

namespace mcvr {

/// The box of set-coded unorm16 positions for the support `support` and
/// precision p: the same lo, and on each axis hi = lo + 2^B_a p 65535 /
/// 65536 for the smallest B_a that reaches the support's hi.
PositionFrame cellFrame(const PositionFrame& support, double precision);

class PositionGrid {
  public:
    /// The grid of a set-coded header; throws CloudError with problem()'s text.
    explicit PositionGrid(const CloudHeader& header);

    /// Why the header's precision cannot be used with its frame and
    /// position encoding, or "" when it can: not a power of two in
    /// [2^-16, 2^16], more than 2^21 cells on an axis, for unorm16 a frame
    /// that is not a cellFrame of at most 2^16 cells an axis, for float32
    /// cells smaller than 16 float steps at the frame's far end.
    static std::string problem(const CloudHeader& header);

    /// Bits per axis B of the codes: every code is below codeLimit() = 2^(3B).
    int axisBits() const { return axisBits_; }
    uint64_t codeLimit() const { return uint64_t(1) << (3 * axisBits_); }
    /// Cells along each axis.
    const std::array<uint32_t, 3>& cells() const { return cells_; }

    /// Morton code of the cell holding a stored position (clamped into the grid).
    uint64_t codeOf(const uint16_t* q) const {
        return mortonEncode(uint32_t(q[0]) >> shift_[0], uint32_t(q[1]) >> shift_[1],
                            uint32_t(q[2]) >> shift_[2]);
    }
    uint64_t codeOf(const float* u) const;

    /// Cell coordinates of a code below codeLimit().
    std::array<uint32_t, 3> cellOf(uint64_t code) const { return morton_(code); }
    bool contains(const std::array<uint32_t, 3>& c) const {
        return c[0] < cells_[0] && c[1] < cells_[1] && c[2] < cells_[2];
    }
    /// The bits of codes below codeLimit() that only cells outside the grid
    /// set: a code c names a cell of the grid when c & outsideBits() is 0.
    uint64_t outsideBits() const { return outsideBits_; }

    /// Writes the stored position of cell c (inside the grid) for the
    /// jitter bits j (8 per axis, x lowest).
    void place(const std::array<uint32_t, 3>& c, uint32_t j, uint16_t* q) const {
        for (size_t a = 0; a < 3; ++a)
            q[a] = static_cast<uint16_t>(c[a] << shift_[a] | slices_[a][(j >> (8 * a)) & 255]);
    }
    void place(const std::array<uint32_t, 3>& c, uint32_t j, float* u) const;

    /// Unorm16: s = 16 - B_a per axis, what place() shifts cell x by. The
    /// slice of jitter byte j is then (j >> (8 - s)) for s <= 8, and
    /// j << (s - 8) | 2^(s - 9) above: vector decoders compute it so.
    const std::array<uint32_t, 3>& unormShifts() const { return shift_; }

  private:
    uint32_t floatCell(int axis, float u) const;

    PositionEncoding encoding_;
    glm::dvec3 lo_;
    double precision_;
    int axisBits_ = 0;
    std::array<uint32_t, 3> cells_{};
    uint64_t outsideBits_ = 0;
    // Unorm16: s = 16 - B_a, and the low s bits of each of the 256 slices.
    std::array<uint32_t, 3> shift_{};
    std::array<std::array<uint16_t, 256>, 3> slices_{};
    MortonDecoder morton_;
};

}  // namespace mcvr
