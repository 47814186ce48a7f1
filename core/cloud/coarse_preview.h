#pragma once
// The preview of a residual cloud's coarse grid: the same kind of grid with
// its knots 2, 4, 8, ... times further apart, a few thousand knots in all,
// so that a slow link shows the coarse image's blurred outline after a few
// kilobytes, long before the whole grid is in. Its section, sent as a
// stream's preview frame (protocol version 4), is
//   0       4  magic "CPRV"
//   4       4  u32 S: knots every S fine voxels, the cloud's K times 2^j,
//              1 <= j <= kMaxPreviewSteps
//   8       4  u32 C: bytes of the compressed knots, at most zlib's bound
//              of the preview's float32 bytes
//   12      C  the knots as IEEE float32, in byte planes ("CRS2" of
//              coarse_section.h), one zlib stream
//   12 + C  4  u32 CRC-32C of bytes [4, 12 + C)
// A preview knot is the tent-weighted mean of the grid's knots within S
// fine voxels, its value kept to 8 significant bits (the low 16 bits of
// its float32 are 0 and deflate to almost nothing). The preview is for the
// eye only: no estimate is computed against it.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/sampling/coarse_grid.h"

namespace mcvr {

/// "CPRV" as its four bytes read as a little-endian u32.
inline constexpr uint32_t kCoarsePreviewMagic = 0x56525043u;
/// A preview holds at most this many knots.
inline constexpr int64_t kMaxPreviewKnots = 8192;
/// S is at most the cloud's K times 2^kMaxPreviewSteps.
inline constexpr int kMaxPreviewSteps = 8;
/// The smallest preview section: magic, spacing, length and CRC.
inline constexpr size_t kMinPreviewSectionBytes = 16;

/// The preview of `grid` whose knots are `spacing` fine voxels apart (a
/// multiple of grid.factor); grid.factor of the result is `spacing`.
CoarseGrid reduceCoarseGrid(const CoarseGrid& grid, int spacing);

/// The spacing of `grid`'s preview: the least K 2^j, j >= 1, that keeps it
/// to kMaxPreviewKnots.
int previewSpacing(const CoarseGrid& grid);

/// The preview section of `grid`, the coarse grid of the residual cloud
/// `header`. Throws CloudError when the grid is not that cloud's.
std::vector<uint8_t> encodePreviewSection(const CloudHeader& header, const CoarseGrid& grid);

/// Checks and decodes a preview section of the residual cloud `header`;
/// `name` stands for it in messages. Throws CloudError for a bad magic or
/// spacing, a length past the bound or the bytes, a CRC mismatch and data
/// that do not inflate to the preview's knots or hold no densities.
CoarseGrid decodePreviewSection(std::span<const uint8_t> section, const CloudHeader& header,
                                const std::string& name);

}  // namespace mcvr
