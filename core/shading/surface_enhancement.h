#pragma once
// Surface-enhanced clouds (the paper's Sec. 5): samples drawn from the
// normalized reconstruction of the gradient magnitude instead of the
// density, by any of the unchanged samplers, so that they concentrate near
// iso-surfaces. The header says so in an extra field,
//
//   "surfaceEnhanced": {"field": "gradientMagnitude", "densityVolumeHash": "<hex>"}
//
// while its volumeHash and totalMass are those of the |g| volume the
// samplers read: a surface-enhanced cloud's content hash (its cache key)
// therefore differs from that of the density cloud drawn with the same
// parameters, with no change to the header's typed fields.

#include <string>

#include "core/cloud/point_cloud.h"
#include "core/sampling/preprocess.h"

namespace mcvr {

/// Name of the header field (CloudHeader::extra) that marks the cloud.
inline constexpr const char* kSurfaceEnhancedField = "surfaceEnhanced";

/// preprocess() of the GradientMagnitudeVolume of `density`, with the
/// header marked as above. Throws as preprocess() does, VolumeError in
/// particular for a volume whose gradient is zero everywhere.
PointCloud preprocessSurfaceEnhanced(SlabSource& density, const PreprocessOptions& options);

/// Whether the header carries the surface-enhancement field.
bool isSurfaceEnhanced(const CloudHeader& header);

/// hashVolume() of the density the cloud's samples come from: the field's
/// densityVolumeHash for a surface-enhanced cloud, volumeHash otherwise.
/// Throws CloudError for a malformed field.
std::string densityVolumeHash(const CloudHeader& header);

}  // namespace mcvr
