#pragma once
// What every connection of a server shares, whichever room's session
// holds it: the transport's limits, the log, the connection and request
// counters, and the registry through which a graceful shutdown stops them.
// The server owns these; sessions hold the references.

#include "server/net/http_limits.h"
#include "server/net/http_metrics.h"
#include "server/net/policy/client_shares.h"
#include "server/net/policy/cors_policy.h"
#include "server/net/policy/host_policy.h"
#include "server/net/server_log.h"
#include "server/net/session_registry.h"

namespace mcvr::server {

struct HttpContext {
    const HttpLimits& limits;
    ServerLog& log;
    HttpMetrics& metrics;
    SessionRegistry& sessions;  ///< every open connection, for a graceful shutdown
    ClientShares& shares;       ///< each client's connections and request rate
    const HostPolicy& hosts;    ///< the names and origins requests may come with
    const CorsPolicy& cors;     ///< which other sites' pages may read the image answers
};

}  // namespace mcvr::server
