#pragma once
// The yardstick the renderer's speed is measured against: the plainest loop
// that reads 6-byte points, projects each with one affine map in single
// precision and adds it into a 32-bit image, on all cores, done the way
// the machine runs it fastest: blocks of pixel indices computed without a
// branch (the compiler vectorizes them, with AVX-512 where there is one),
// samples outside the image sent to one extra slot, one image per worker,
// summed at the end. It does nothing a real renderer could skip, and less
// than an exact one must (its floors may differ from the double ones at
// pixel edges), so "renderer time / bare-loop time" says how much the
// renderer pays for being correct and general.

#include <cstdint>
#include <vector>

#include "core/render/camera.h"
#include "core/render/pixel_map.h"

namespace mcvr {

/// The loop and its worker images, kept from one run to the next as a
/// renderer keeps its own.
class BareProjectionLoop {
  public:
    /// Counts n unorm16 points (3 per point) into `image` (W*H, zeroed
    /// here) with the orthographic map `map`; returns the points that
    /// landed inside.
    uint64_t run(const uint16_t* points, uint64_t n, const PixelMap& map, ImageSize size,
                 std::vector<uint32_t>& image);

  private:
    std::vector<std::vector<uint32_t>> parts_;
};

}  // namespace mcvr
