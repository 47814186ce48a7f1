#include "core/shading/weighted_image.h"

#include "core/render/film.h"
#include "core/util/error.h"

namespace mcvr {

WeightedAccumulator weightedImage(const PointCloud& cloud, uint64_t samples, const Camera& camera,
                                  RenderMode mode, const ShadingScene& scene) {
    Film film(cloud.header(), {camera.size(), mode, scene, kDefaultBrightness});
    if (!film.weights())
        throw ArgumentError(
            "weightedImage makes shaded and depth-cued images; X-ray images count samples in an "
            "Accumulator");
    film.addSamples(cloud, 0, samples, camera);
    return std::move(film).takeWeights();
}

}  // namespace mcvr
