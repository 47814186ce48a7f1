#include "server/stream/preview_cache.h"

namespace mcvr::server {

PreviewCache::Section PreviewCache::get(const std::string& hash,
                                        const std::function<std::vector<uint8_t>()>& make) {
    {
        std::lock_guard lock(mutex_);
        if (auto it = entries_.find(hash); it != entries_.end()) {
            uses_.splice(uses_.begin(), uses_, it->second.use);
            return it->second.section;
        }
    }
    auto section = std::make_shared<const std::vector<uint8_t>>(make());
    std::lock_guard lock(mutex_);
    if (auto it = entries_.find(hash); it != entries_.end()) return it->second.section;
    uses_.push_front(hash);
    entries_.emplace(hash, Entry{section, uses_.begin()});
    while (entries_.size() > capacity_) {
        entries_.erase(uses_.back());
        uses_.pop_back();
    }
    return section;
}

size_t PreviewCache::size() const {
    std::lock_guard lock(mutex_);
    return entries_.size();
}

}  // namespace mcvr::server
