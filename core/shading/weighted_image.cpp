#include "core/shading/weighted_image.h"

#include <algorithm>
#include <optional>

#include "core/shading/normal_pass.h"
#include "core/shading/shading_table.h"
#include "core/util/error.h"

namespace mcvr {

WeightedAccumulator weightedImage(const PointCloud& cloud, uint64_t samples, const Camera& camera,
                                  RenderMode mode, const ShadingScene& scene) {
    if (mode == RenderMode::XRay)
        throw ArgumentError(
            "weightedImage makes shaded and depth-cued images; X-ray images "
            "count samples in an Accumulator");
    const uint64_t n = std::min(samples, cloud.size());
    std::optional<ShadingTable> table;
    std::span<const uint8_t> normals;
    if (mode == RenderMode::Shaded) {
        const auto index = cloud.findAttribute(kNormalAttribute);
        if (!index)
            throw ArgumentError("a shaded image needs a cloud with normals; cloud " +
                                cloud.header().contentHash() +
                                " has none (preprocess with --normals)");
        normals = cloud.attribute(*index).subspan(0, 2 * n);
        table.emplace(scene);
    }
    WeightedAccumulator acc(camera.size(), renderModeChannels(mode));
    acc.add(cloud.header(), cloud.positions().subblock(0, n), normals, camera,
            {table ? &*table : nullptr, scene.depthCue});
    return acc;
}

}  // namespace mcvr
