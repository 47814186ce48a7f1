#pragma once
// The clouds of one volume in the server's cloud cache, as a stream asks
// for them (StreamClouds): the cache's refusals become the protocol's error
// codes, files open through openChunkFile, and the cloud being sent is held
// against eviction. A cloud named by its hash alone is found only when the
// stream may see it: a guarded volume's cloud on its own volume's stream,
// never through another volume's (its hash opens nothing by itself).

#include <functional>
#include <string>

#include "server/cache/cloud_cache.h"
#include "server/catalogue/volume_catalogue.h"
#include "server/stream/stream_clouds.h"

namespace mcvr::server {

class CacheClouds final : public StreamClouds {
  public:
    /// Whether a stream of the volume may send a cloud drawn from the volume
    /// content of this hash.
    using Visible = std::function<bool(const std::string& volumeHash)>;
    /// `quota`: whether the stream's builds count against the volume's limit.
    CacheClouds(CloudCache& cache, CatalogueVolume volume, CloudQuota quota, Visible visible);

    CloudStatus request(const protocol::CloudParams& params) override;
    std::optional<std::filesystem::path> find(const std::string& hash, bool* checking) override;
    std::unique_ptr<ChunkSource> open(const std::filesystem::path& path) override;

  private:
    CloudCache& cache_;
    const CatalogueVolume volume_;
    const CloudQuota quota_;
    const Visible visible_;
    /// The lease of the cloud last found: held for the stream's life, so
    /// the cloud it sends is not evicted meanwhile.
    std::shared_ptr<const FileLock> lease_;
};

}  // namespace mcvr::server
