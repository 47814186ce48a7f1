#include "server/stream/cache_clouds.h"

#include "protocol/protocol_error.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

// The cache refuses with HttpErrors: 503 when its job queue is full.
protocol::ProtocolError protocolErrorOf(const HttpError& e) {
    const bool busy = e.status() == beast_http::status::service_unavailable;
    return protocol::ProtocolError(
        e.what(), busy ? protocol::ErrorCode::Busy : protocol::ErrorCode::Internal);
}

}  // namespace

CacheClouds::CacheClouds(CloudCache& cache, CatalogueVolume volume)
    : cache_(cache), volume_(std::move(volume)) {}

CloudStatus CacheClouds::request(const protocol::CloudParams& params) {
    try {
        return cache_.request(volume_, params, true);
    } catch (const HttpError& e) {
        throw protocolErrorOf(e);
    }
}

std::optional<std::filesystem::path> CacheClouds::find(const std::string& hash, bool* checking) {
    try {
        const auto file = cache_.find(hash, checking);
        if (!file) return std::nullopt;
        return file->path;
    } catch (const HttpError& e) {
        throw protocolErrorOf(e);
    }
}

std::unique_ptr<ChunkSource> CacheClouds::open(const std::filesystem::path& path) {
    return openChunkFile(path);
}

}  // namespace mcvr::server
