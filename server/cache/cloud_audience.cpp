#include "server/cache/cloud_audience.h"

namespace mcvr::server {

// Volume hashes are looked up as the cache knows them: a volume's is known
// from its first cloud request on (and across restarts), so a cloud the
// routes told of always finds its volume.
CloudAudience cloudAudience(const VolumeAccess& access, VolumeHashCache& hashes,
                            const std::string& volumeHash) {
    CloudAudience audience;
    const VolumeTokens& tokens = access.tokens();
    if (!tokens.guardsAny()) {
        audience.open = true;
        return audience;
    }
    for (const CatalogueVolume& v : access.catalogue().list()) {
        if (hashes.find(v) != volumeHash) continue;
        if (!tokens.guards(v.name)) {
            audience.open = true;
            audience.guardedBy.clear();
            return audience;
        }
        audience.guardedBy.push_back(v.name);
    }
    return audience;
}

}  // namespace mcvr::server
