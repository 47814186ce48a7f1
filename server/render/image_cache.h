#pragma once
// Encoded images kept for identical requests: a least-recently-used map from
// an image's ETag to its bytes, bounded by the bytes it holds. Entries are
// shared read-only, so a hit costs one lookup and no copy while the
// response is written.

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

namespace mcvr::server {

/// One encoded image and what its response headers say about it.
struct RenderedImage {
    std::string bytes;
    std::string mediaType;
    uint64_t samples = 0;       ///< X-Samples
    double estimatedRms = 0.0;  ///< X-Estimated-RMSE, gray levels
};

/// The X-Estimated-RMSE header's spelling of an error: six significant digits.
std::string rmseHeaderValue(double rms);

class ImageCache {
  public:
    explicit ImageCache(size_t maxBytes) : maxBytes_(maxBytes) {}

    /// The image stored under `key`, now the most recently used; null if none.
    std::shared_ptr<const RenderedImage> find(const std::string& key);
    /// Stores `image` (replacing one under the same key) and evicts the least
    /// recently used entries until the total fits. An image larger than the
    /// whole bound is not kept.
    void insert(const std::string& key, std::shared_ptr<const RenderedImage> image);

    size_t bytes() const;    ///< held now: image bytes plus keys
    size_t entries() const;  ///< images held now

  private:
    struct Entry {
        std::string key;
        std::shared_ptr<const RenderedImage> image;
        size_t bytes;
    };
    void eraseLocked(std::list<Entry>::iterator it);

    size_t maxBytes_;
    mutable std::mutex mutex_;
    std::list<Entry> order_;  ///< most recently used first
    std::unordered_map<std::string, std::list<Entry>::iterator> index_;
    size_t bytes_ = 0;
};

}  // namespace mcvr::server
