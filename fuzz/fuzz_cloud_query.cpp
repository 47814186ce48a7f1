// Fuzz target: the query of a cloud request (protocol/cloud_query.h), decoded
// from a request target's query string as the server decodes it.

#include <cstdint>
#include <string>

#include "core/util/error.h"
#include "protocol/cloud_query.h"
#include "protocol/limits.h"
#include "server/net/request_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string target =
        "/api/v1/volumes/v/cloud?" + std::string(reinterpret_cast<const char*>(data), size);
    try {
        const mcvr::protocol::Query query = mcvr::server::parseTarget(target).query;
        (void)mcvr::protocol::parseBuildFlag(query);
        (void)mcvr::protocol::parseCloudQuery(query, mcvr::protocol::kMaxSamples);
    } catch (const mcvr::Error&) {
    }
    return 0;
}
