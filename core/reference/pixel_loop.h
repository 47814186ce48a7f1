#pragma once
// The loop every ray-based reference renderer shares: one value per pixel,
// rows dealt out to the workers in turn so that the costly rows through the
// middle of a volume do not all land on one thread.

#include <cstdint>
#include <functional>
#include <vector>

#include "core/render/camera.h"

namespace mcvr {

/// W * H values, row 0 at the top, from pixel(u, v, worker); `worker` is in
/// [0, workerCount()) and lets callers keep per-thread counters.
std::vector<double> forEachPixel(ImageSize size,
                                 const std::function<double(int u, int v, int worker)>& pixel);

}  // namespace mcvr
