#pragma once
// The cloud stream's route: GET /api/v1/volumes/{name}/stream, a WebSocket
// (protocol/README.md). An upgrade to it for a volume the request may see
// takes the connection over into a StreamSession; any other request to it
// is told to upgrade (426).

#include "server/catalogue/volume_access.h"
#include "server/catalogue/volume_hash_cache.h"
#include "server/net/router.h"
#include "server/stream/stream_context.h"

namespace mcvr::server {

/// `hashes`: the volumes' content hashes, by which a cloud named by its
/// hash alone is known to be the stream's volume's or open (CacheClouds).
void addStreamRoutes(Router& router, const VolumeAccess& access, VolumeHashCache& hashes,
                     StreamContext& context);

}  // namespace mcvr::server
