#pragma once
// The cache's routes (server/README.md lists their parameters):
//   GET /api/v1/volumes/{name}/cloud?samples=&method=&kernel=&seed=&build=
//       the state of a volume's cloud, its job started on first request
//   GET /api/v1/clouds/{hash}[?ticket=]
//       a ready cloud's bytes, with ranges and ETags; a guarded volume's
//       only with its token or the signed URL the cloud route gives

#include <cstdint>

#include "server/cache/cloud_cache.h"
#include "server/catalogue/volume_access.h"
#include "server/net/router.h"

namespace mcvr::server {

/// `maxSamples` caps the clouds a request may ask to be built.
void addCloudRoutes(Router& router, const VolumeAccess& access, VolumeHashCache& hashes,
                    CloudCache& clouds, uint64_t maxSamples);

}  // namespace mcvr::server
