#include "server/stream/cache_clouds.h"

#include "core/util/error.h"
#include "protocol/protocol_error.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

// The cache refuses with HttpErrors: 503 when its job queue is full, 403
// and 507 past a limit on what may be built.
protocol::ProtocolError protocolErrorOf(const HttpError& e) {
    using protocol::ErrorCode;
    if (e.code() == ApiError::TooManyClouds || e.code() == ApiError::CacheFull)
        return protocol::ProtocolError(e.what(), ErrorCode::LimitExceeded);
    const bool busy = e.status() == beast_http::status::service_unavailable;
    return protocol::ProtocolError(e.what(), busy ? ErrorCode::Busy : ErrorCode::Internal);
}

// A cache file's chunks, whose read errors name the file as a client may
// see it (CloudCache::forClients).
class ClientNamedChunks final : public ChunkSource {
  public:
    ClientNamedChunks(std::unique_ptr<ChunkSource> chunks, const CloudCache& cache)
        : chunks_(std::move(chunks)), cache_(cache) {}

    const CloudHeader& header() const override { return chunks_->header(); }
    uint64_t bytes(uint64_t first, uint64_t count) const override {
        return chunks_->bytes(first, count);
    }
    std::vector<uint8_t> read(uint64_t first, uint64_t count) override {
        try {
            return chunks_->read(first, count);
        } catch (const Error& e) {
            throw Error(cache_.forClients(e.what()));
        }
    }
    std::vector<uint8_t> readCoarseSection() override {
        try {
            return chunks_->readCoarseSection();
        } catch (const Error& e) {
            throw Error(cache_.forClients(e.what()));
        }
    }

  private:
    std::unique_ptr<ChunkSource> chunks_;
    const CloudCache& cache_;
};

}  // namespace

CacheClouds::CacheClouds(CloudCache& cache, CatalogueVolume volume, CloudQuota quota,
                         Visible visible)
    : cache_(cache), volume_(std::move(volume)), quota_(quota), visible_(std::move(visible)) {}

CloudStatus CacheClouds::request(const protocol::CloudParams& params) {
    try {
        return cache_.request(volume_, params, true, quota_);
    } catch (const HttpError& e) {
        throw protocolErrorOf(e);
    }
}

std::optional<std::filesystem::path> CacheClouds::find(const std::string& hash, bool* checking) {
    try {
        std::optional<PendingCloud> pending;
        const auto file = cache_.find(hash, &pending);
        // Another volume's cloud, ready or not, is as absent as no cloud.
        if (checking) *checking = pending && visible_(pending->volumeHash);
        if (!file || !visible_(file->volumeHash)) return std::nullopt;
        lease_ = file->lease;
        return file->path;
    } catch (const HttpError& e) {
        throw protocolErrorOf(e);
    }
}

std::unique_ptr<ChunkSource> CacheClouds::open(const std::filesystem::path& path) {
    try {
        return std::make_unique<ClientNamedChunks>(openChunkFile(path), cache_);
    } catch (const Error& e) {
        throw Error(cache_.forClients(e.what()));
    }
}

}  // namespace mcvr::server
