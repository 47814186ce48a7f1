#pragma once
// The yardstick the renderer's speed is measured against: the plainest loop
// that reads 6-byte points, projects each with one affine map and adds it
// into a 32-bit image, on all cores. It does nothing a real renderer could
// skip, so "renderer time / bare-loop time" says how much the renderer pays
// for being correct and general.

#include <cstdint>
#include <vector>

#include "core/render/camera.h"
#include "core/render/pixel_map.h"

namespace mcvr {

/// Counts n unorm16 points (3 per point) into `image` (W*H, zeroed here)
/// with the orthographic map `map`; returns the points that landed inside.
uint64_t bareProjectionLoop(const uint16_t* points, uint64_t n, const PixelMap& map, ImageSize size,
                            std::vector<uint32_t>& image);

}  // namespace mcvr
