#pragma once
// Clouds held in memory for rendering, by content hash: the last few used
// (a count bound; a 16M-sample cloud is 96 MB, 128 MB with normals). A
// cloud is read from its checked file once, by the first request that
// needs it; requests that come while it is read wait for that read
// instead of starting their own.

#include <filesystem>
#include <list>
#include <memory>
#include <mutex>
#include <string>

#include "core/cloud/point_cloud.h"
#include "core/render/coarse_projection.h"

namespace mcvr::server {

/// A cloud as images are drawn from it: its samples and, for a residual
/// cloud, the field h of the coarse grid whose projection they refine, made
/// once for every view drawn from it.
struct LoadedCloud {
    PointCloud cloud;
    std::shared_ptr<const CoarseField> coarse;
};

class LoadedClouds {
  public:
    explicit LoadedClouds(size_t maxClouds) : maxClouds_(maxClouds) {}

    /// The cloud `hash`, read from `path` unless it is held. Throws what
    /// readCloud throws (CloudError for a damaged file).
    std::shared_ptr<const LoadedCloud> get(const std::string& hash,
                                           const std::filesystem::path& path);

  private:
    struct Entry {
        std::string hash;
        std::mutex loading;  ///< held while the file is read
        std::shared_ptr<const LoadedCloud> cloud;
    };

    size_t maxClouds_;
    std::mutex mutex_;
    std::list<std::shared_ptr<Entry>> entries_;  ///< most recently used first
};

}  // namespace mcvr::server
