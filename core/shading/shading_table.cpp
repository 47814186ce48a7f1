#include "core/shading/shading_table.h"

#include "core/shading/lambert_shading.h"
#include "core/shading/normal_encoding.h"

namespace mcvr {

ShadingTable::ShadingTable(const ShadingScene& unchecked) : values_(4 * 65536) {
    const ShadingScene scene = validatedScene(unchecked);
    for (uint32_t code = 0; code < 65536; ++code) {
        const glm::dvec3 s = lambertShading(scene, decodeOct16(static_cast<uint16_t>(code)));
        for (int c = 0; c < 3; ++c) values_[4 * code + size_t(c)] = static_cast<float>(s[c]);
        values_[4 * code + 3] = 1.0f;
    }
}

}  // namespace mcvr
