#pragma once
// Who may fetch a cloud's bytes (GET /api/v1/clouds/{hash}): a cloud is its
// volume's samples, so it is guarded exactly when the content it was drawn
// from is that of a guarded volume and of no open one. On a server with
// tokens a cloud whose content no volume of the data folder has now (a
// volume changed or removed since) is nobody's, and is not served: it may
// hold what a guarded volume held.

#include <string>
#include <vector>

#include "server/catalogue/volume_access.h"
#include "server/catalogue/volume_hash_cache.h"

namespace mcvr::server {

struct CloudAudience {
    bool open = false;  ///< anyone's: no tokens, or an open volume has its content
    /// Otherwise the guarded volumes whose tokens open it; none for nobody's.
    std::vector<std::string> guardedBy;
};

/// The audience of a cloud drawn from the volume content `volumeHash`.
CloudAudience cloudAudience(const VolumeAccess& access, VolumeHashCache& hashes,
                            const std::string& volumeHash);

}  // namespace mcvr::server
