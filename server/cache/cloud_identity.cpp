#include "server/cache/cloud_identity.h"

#include "core/cloud/image_target.h"

namespace mcvr::server {

PreprocessOptions preprocessOptions(const protocol::CloudParams& params, const VolumeInfo& volume) {
    PreprocessOptions o;
    o.method = params.method;
    o.kernel = params.kernel;
    o.samples = params.samples;
    o.seed = params.seed;
    o.chunkSamples = params.chunks.chunkSamples;
    o.chunkSchedule = params.chunks.schedule;
    o.coding = params.coding;
    o.precision = params.image ? precisionForImages(volume, *params.image) : params.precision;
    return o;
}

VolumeOpenOptions openOptions(const protocol::CloudParams& params) {
    VolumeOpenOptions o;
    o.density = params.density;
    return o;
}

VolumeInfo mappedInfo(const VolumeInfo& volume, const protocol::CloudParams& params) {
    VolumeInfo info = volume;
    info.density = params.density;
    return info;
}

CloudHeader cloudIdentity(const VolumeInfo& volume, const std::string& volumeHash,
                          const PreprocessOptions& options,
                          const std::vector<std::string>& attributes) {
    CloudHeader h = cloudHeaderFor(volume, options);
    h.volumeHash = volumeHash;
    h.attributes = attributes;
    return h;
}

}  // namespace mcvr::server
