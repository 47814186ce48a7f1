#pragma once
// The preview frames' sections of residual clouds, made once per cloud for
// every stream that sends one: a preview (core/cloud/coarse_preview.h) is a
// few kilobytes, but making it inflates the cloud's whole coarse section.
// Holds the previews of the clouds streamed last, up to a count.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace mcvr::server {

class PreviewCache {
  public:
    using Section = std::shared_ptr<const std::vector<uint8_t>>;

    explicit PreviewCache(size_t capacity = 64) : capacity_(capacity) {}

    /// The preview section of cloud `hash`: the one held, else what `make`
    /// gives, held from then on (the least recently used one goes past the
    /// capacity). `make` runs without the lock, so two streams that start at
    /// once may both make it; they make the same bytes. Whatever `make`
    /// throws passes through, and nothing is held then.
    Section get(const std::string& hash, const std::function<std::vector<uint8_t>()>& make);

    /// Previews held now.
    size_t size() const;

  private:
    struct Entry {
        Section section;
        std::list<std::string>::iterator use;
    };

    const size_t capacity_;
    mutable std::mutex mutex_;
    std::list<std::string> uses_;  ///< hashes, most recently used first
    std::map<std::string, Entry> entries_;
};

}  // namespace mcvr::server
