#pragma once
// The parts of a running server that routes and sessions share. The server
// owns them; everything else holds references.

#include "server/http/cloud_cache.h"
#include "server/http/server_config.h"
#include "server/http/server_log.h"
#include "server/http/server_metrics.h"
#include "server/http/session_registry.h"
#include "server/http/volume_catalogue.h"
#include "server/http/volume_hash_cache.h"
#include "server/http/volume_tokens.h"

namespace mcvr::http {

struct ServerContext {
    const ServerConfig& config;
    ServerLog& log;
    ServerMetrics& metrics;
    VolumeCatalogue& catalogue;
    VolumeHashCache& hashes;
    CloudCache& clouds;
    SessionRegistry& sessions;   ///< every open connection, for a graceful shutdown
    const VolumeTokens& tokens;  ///< who may see which volume (serve --tokens)
};

}  // namespace mcvr::http
