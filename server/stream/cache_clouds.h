#pragma once
// The clouds of one volume in the server's cloud cache, as a stream asks
// for them (StreamClouds): the cache's refusals become the protocol's error
// codes, and files open through openChunkFile.

#include "server/cache/cloud_cache.h"
#include "server/catalogue/volume_catalogue.h"
#include "server/stream/stream_clouds.h"

namespace mcvr::server {

class CacheClouds final : public StreamClouds {
  public:
    CacheClouds(CloudCache& cache, CatalogueVolume volume);

    CloudStatus request(const protocol::CloudParams& params) override;
    std::optional<std::filesystem::path> find(const std::string& hash, bool* checking) override;
    std::unique_ptr<ChunkSource> open(const std::filesystem::path& path) override;

  private:
    CloudCache& cache_;
    const CatalogueVolume volume_;
};

}  // namespace mcvr::server
