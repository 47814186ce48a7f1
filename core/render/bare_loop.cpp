#include "core/render/bare_loop.h"

#include <algorithm>

#include "core/util/parallel.h"

namespace mcvr {

uint64_t bareProjectionLoop(const uint16_t* points, uint64_t n, const PixelMap& map, ImageSize size,
                            std::vector<uint32_t>& image) {
    const size_t pixels = size_t(size.pixels());
    std::vector<std::vector<uint32_t>> parts(static_cast<size_t>(workerCount()));
    std::vector<uint64_t> inside(parts.size(), 0);
    const float a0 = float(map.m[0]), a1 = float(map.m[1]), a2 = float(map.m[2]), a3 = float(map.m[3]);
    const float b0 = float(map.m[4]), b1 = float(map.m[5]), b2 = float(map.m[6]), b3 = float(map.m[7]);
    const int w = size.width, h = size.height;
    parallelFor(0, int64_t(n), 1 << 16, [&](int worker, int64_t begin, int64_t end) {
        auto& img = parts[size_t(worker)];
        img.assign(pixels, 0);
        uint64_t in = 0;
        for (int64_t k = begin; k < end; ++k) {
            const float q0 = points[3 * k], q1 = points[3 * k + 1], q2 = points[3 * k + 2];
            const int x = int(a0 * q0 + a1 * q1 + a2 * q2 + a3);
            const int y = int(b0 * q0 + b1 * q1 + b2 * q2 + b3);
            if (unsigned(x) < unsigned(w) && unsigned(y) < unsigned(h)) {
                ++img[size_t(y) * size_t(w) + size_t(x)];
                ++in;
            }
        }
        inside[size_t(worker)] = in;
    });
    image.assign(pixels, 0);
    for (const auto& img : parts)
        if (!img.empty())
            for (size_t p = 0; p < pixels; ++p) image[p] += img[p];
    uint64_t total = 0;
    for (uint64_t in : inside) total += in;
    return total;
}

}  // namespace mcvr
