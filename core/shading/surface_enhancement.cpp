#include "core/shading/surface_enhancement.h"

#include <nlohmann/json.hpp>

#include "core/shading/gradient_magnitude_volume.h"
#include "core/util/error.h"

namespace mcvr {

PointCloud preprocessSurfaceEnhanced(SlabSource& density, const PreprocessOptions& options) {
    GradientMagnitudeVolume magnitude(density);
    PointCloud cloud = preprocess(magnitude, options);
    const nlohmann::json field = {{"field", "gradientMagnitude"},
                                  {"densityVolumeHash", magnitude.densityHash()}};
    cloud.header().extra[kSurfaceEnhancedField] = field.dump();
    return cloud;
}

bool isSurfaceEnhanced(const CloudHeader& header) {
    return header.extra.count(kSurfaceEnhancedField) != 0;
}

std::string densityVolumeHash(const CloudHeader& header) {
    const auto it = header.extra.find(kSurfaceEnhancedField);
    if (it == header.extra.end()) return header.volumeHash;
    const nlohmann::json field = nlohmann::json::parse(it->second, nullptr, false);
    if (!field.is_object() || !field.contains("densityVolumeHash") ||
        !field["densityVolumeHash"].is_string())
        throw CloudError("cloud header: field \"" + std::string(kSurfaceEnhancedField) + "\" is " +
                         it->second + "; expected an object with a string \"densityVolumeHash\"");
    return field["densityVolumeHash"].get<std::string>();
}

}  // namespace mcvr
