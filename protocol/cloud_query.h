#pragma once
// The query of GET /api/v1/volumes/{name}/cloud: the cloud's parameters as
// query parameters, and whether to build it when it is not ready.

#include <cstdint>
#include <map>
#include <string>

#include "protocol/cloud_params.h"
#include "protocol/density_query.h"

namespace mcvr::protocol {

using Query = std::map<std::string, std::string>;

/// The parameters of a query: samples (default 16M; K, M, G suffixes),
/// method (mc), kernel (tent), seed, normals (0 or 1), residual (K = 2, 4
/// or 8, with the tent kernel and no normals), chunks (4K..16K, the
/// forms of `preprocess --chunk-schedule`), coding (set or plain), precision
/// (a power of two, 1/4 by default) or size (WxH) with max_zoom (1), the
/// density parameters (protocol/density_query.h, `tf` read through
/// `lookup`), the sample count rounded for the method. Throws ParameterError naming the
/// parameter for a bad value, a sample count above `maxSamples`, or a
/// parameter it does not know. `ignored` names a parameter the route takes
/// for itself (such as "build") that is accepted without being one of these.
CloudParams parseCloudQuery(const Query& query, uint64_t maxSamples,
                            const TransferLookup& lookup = {},
                            const std::string& ignored = "build");

/// The `build` parameter: 1, true (the default), 0 or false. Throws
/// ParameterError for any other value.
bool parseBuildFlag(const Query& query);

}  // namespace mcvr::protocol
