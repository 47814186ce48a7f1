#pragma once
// The coarse-grid section of a residual cloud file (format version 3),
// between the header and the first chunk (cloud_format.h):
//   0      4  magic "CRS2" (shuffled) or "CRSE" (plain)
//   4      4  u32 C: bytes of the compressed grid, at most
//             maxCoarseSectionPayload(header)
//   8      C  the knots' values (coarse_grid.h) as IEEE float32,
//             little-endian, x fastest, compressed as one zlib stream
//   8 + C  4  u32 CRC-32C of bytes [4, 8 + C)
// The grid's dims follow from the header's volume dims and residual factor.
// "CRSE" deflates the knots' bytes as they stand; "CRS2" deflates their
// byte planes, the lowest byte of every knot first, then the next, so that
// the exponents and high mantissa bytes of neighbouring knots, which agree
// far more often than the low bytes, make long runs for zlib. Both are the
// float32 bits exactly: the residuals stay the ones computed against them.
// New files write "CRS2"; readers take both.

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
/// "CRS2" as its four bytes read as a little-endian u32.
inline constexpr uint32_t kCoarseShuffledMagic = 0x32535243u;

/// How a section lays out the knots' bytes before zlib.
enum class CoarseEncoding {
    Plain,     ///< "CRSE": knot after knot
    Shuffled,  ///< "CRS2": byte plane after byte plane
};

/// The largest C a section of this header's grid may hold (zlib's bound).
uint64_t maxCoarseSectionPayload(const CloudHeader& header);

/// The framed section of `grid`, the coarse grid of the residual cloud
/// `header` describes. Throws CloudError when the grid is not that cloud's.
std::vector<uint8_t> encodeCoarseSection(const CloudHeader& header, const CoarseGrid& grid,
                                         CoarseEncoding encoding = CoarseEncoding::Shuffled);

/// Reads and checks one section from `in` for the residual cloud `header`;
/// `name` stands for the input in messages. Throws CloudError on a bad
/// magic, a length past the bound, a truncated section, a CRC mismatch or
/// data that does not inflate to the grid.
CoarseGrid readCoarseSection(std::istream& in, const CloudHeader& header, const std::string& name);

/// The knots' float32 bytes in `encoding`'s order: what a section deflates.
std::vector<uint8_t> knotBytes(std::span<const float> values, CoarseEncoding encoding);
/// The inverse of knotBytes: `values.size()` knots from `raw`.
void knotValues(std::span<const uint8_t> raw, CoarseEncoding encoding, std::span<float> values);
/// Throws CloudError, naming `name`, for a knot that is not a density.
void checkCoarseKnots(std::span<const float> values, const std::string& name);

/// `section`, a whole section of the residual cloud `header`, in
/// `encoding`: itself when it is in that encoding already, else its grid
/// encoded anew (for readers that know "CRSE" only). Throws CloudError as
/// readCoarseSection does.
std::vector<uint8_t> recodeCoarseSection(const CloudHeader& header,
                                         std::span<const uint8_t> section, CoarseEncoding encoding);

}  // namespace mcvr
