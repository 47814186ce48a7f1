#include "core/reference/pixel_loop.h"

#include "core/util/parallel.h"

namespace mcvr {

std::vector<double> forEachPixel(ImageSize size,
                                 const std::function<double(int u, int v, int worker)>& pixel) {
    std::vector<double> image(size_t(size.pixels()), 0.0);
    const int workers = workerCount();
    parallelFor(0, workers, 1, [&](int, int64_t begin, int64_t end) {
        for (int64_t w = begin; w < end; ++w)
            for (int v = int(w); v < size.height; v += workers)
                for (int u = 0; u < size.width; ++u)
                    image[size_t(v) * size_t(size.width) + size_t(u)] = pixel(u, v, int(w));
    });
    return image;
}

}  // namespace mcvr
