#include "core/render/bare_loop.h"

#include <algorithm>
#include <array>

#include "core/util/cpu_features.h"
#include "core/util/parallel.h"

namespace mcvr {

namespace {

constexpr int kBlock = 512;

/// The float rows of the map and the image size.
struct BareMap {
    std::array<float, 8> m;
    int width, height;
};

/// A block's pixel indices without a branch, then its increments.
[[gnu::always_inline]] inline void countBlock(const uint16_t* __restrict q, int n, const BareMap& p,
                                              uint32_t* __restrict image) {
    alignas(64) uint32_t index[kBlock];
    const int w = p.width, h = p.height;
    const uint32_t outside = uint32_t(w) * uint32_t(h);
    const std::array<float, 8> m = p.m;
    for (int k = 0; k < n; ++k) {
        const float a = q[3 * k], b = q[3 * k + 1], c = q[3 * k + 2];
        const float x = m[0] * a + m[1] * b + m[2] * c + m[3];
        const float y = m[4] * a + m[5] * b + m[6] * c + m[7];
        // Truncation is the floor where x, y >= 0.
        const int ix = int(x), iy = int(y);
        const bool inside = (x >= 0.0f) & (y >= 0.0f) & (ix < w) & (iy < h);
        index[k] = inside ? uint32_t(iy * w + ix) : outside;
    }
    for (int k = 0; k < n; ++k) ++image[index[k]];
}

[[gnu::always_inline]] inline void countRange(const uint16_t* q, int64_t n, const BareMap& p,
                                              uint32_t* image) {
    for (int64_t first = 0; first < n; first += kBlock)
        countBlock(q + 3 * first, int(std::min<int64_t>(kBlock, n - first)), p, image);
}

void countBaseline(const uint16_t* q, int64_t n, const BareMap& p, uint32_t* image) {
    countRange(q, n, p, image);
}

__attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,prefer-vector-width=512"))) void
countAvx512(const uint16_t* q, int64_t n, const BareMap& p, uint32_t* image) {
    countRange(q, n, p, image);
}

}  // namespace

uint64_t BareProjectionLoop::run(const uint16_t* points, uint64_t n, const PixelMap& map,
                                 ImageSize size, std::vector<uint32_t>& image) {
    const size_t pixels = size_t(size.pixels());
    BareMap p{{}, size.width, size.height};
    for (size_t i = 0; i < 8; ++i) p.m[i] = float(map.m[i]);
    std::vector<std::vector<uint32_t>>& parts = parts_;
    parts.resize(static_cast<size_t>(workerCount()));
    for (auto& img : parts) img.clear();
    parallelFor(0, int64_t(n), 1 << 16, [&](int worker, int64_t begin, int64_t end) {
        auto& img = parts[size_t(worker)];
        img.assign(pixels + 1, 0);
        if (hasAvx512Dq()) {
            countAvx512(points + 3 * begin, end - begin, p, img.data());
            clearUpperVectorState();
        } else {
            countBaseline(points + 3 * begin, end - begin, p, img.data());
        }
    });
    image.assign(pixels, 0);
    parallelFor(0, int64_t(pixels), 1 << 16, [&](int, int64_t begin, int64_t end) {
        for (const auto& img : parts)
            if (!img.empty())
                for (int64_t i = begin; i < end; ++i) image[size_t(i)] += img[size_t(i)];
    });
    uint64_t outside = 0;
    for (const auto& img : parts)
        if (!img.empty()) outside += img[pixels];
    return n - outside;
}

}  // namespace mcvr
