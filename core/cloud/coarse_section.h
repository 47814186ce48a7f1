#pragma once
// The coarse-grid section of a residual cloud file (format version 3),
// between the header and the first chunk (cloud_format.h):
//   0      4  magic "CRSE"
//   4      4  u32 C: bytes of the compressed grid, at most
//             maxCoarseSectionPayload(header)
//   8      C  the knots' values (coarse_grid.h) as IEEE float32,
//             little-endian, x fastest, compressed as one zlib stream
//   8 + C  4  u32 CRC-32C of bytes [4, 8 + C)
// The grid's dims follow from the header's volume dims and residual factor.

#include <cstdint>
#include <istream>
#include <span>
#include <string>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/sampling/coarse_grid.h"

namespace mcvr {

/// "CRSE" as its four bytes read as a little-endian u32.
inline constexpr uint32_t kCoarseMagic = 0x45535243u;

/// The largest C a section of this header's grid may hold (zlib's bound).
uint64_t maxCoarseSectionPayload(const CloudHeader& header);

/// The framed section of `grid`, the coarse grid of the residual cloud
/// `header` describes. Throws CloudError when the grid is not that cloud's.
std::vector<uint8_t> encodeCoarseSection(const CloudHeader& header, const CoarseGrid& grid);

/// Reads and checks one section from `in` for the residual cloud `header`;
/// `name` stands for the input in messages. Throws CloudError on a bad
/// magic, a length past the bound, a truncated section, a CRC mismatch or
/// data that does not inflate to the grid.
CoarseGrid readCoarseSection(std::istream& in, const CloudHeader& header, const std::string& name);

}  // namespace mcvr
