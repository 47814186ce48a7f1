#pragma once
// The catalogue's routes (server/README.md lists their fields):
//   GET /api/v1/volumes          every volume the request may see
//   GET /api/v1/volumes/{name}   one volume: geometry, content hash, the
//                                Eq. 17 budgets, and its cloud and stream URLs
//   GET /api/v1/volumes/{name}/ticket  a signed URL's ticket for its image
//                                routes (a guarded volume, with its token)

#include "server/catalogue/volume_access.h"
#include "server/catalogue/volume_hash_cache.h"
#include "server/net/router.h"

namespace mcvr::server {

void addCatalogueRoutes(Router& router, const VolumeAccess& access, VolumeHashCache& hashes);

}  // namespace mcvr::server
