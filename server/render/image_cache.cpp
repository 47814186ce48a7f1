#include "server/render/image_cache.h"

#include <cstdio>

namespace mcvr::server {

std::string rmseHeaderValue(double rms) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", rms);
    return text;
}

std::shared_ptr<const RenderedImage> ImageCache::find(const std::string& key) {
    std::lock_guard lock(mutex_);
    auto it = index_.find(key);
    if (it == index_.end()) return nullptr;
    order_.splice(order_.begin(), order_, it->second);
    return it->second->image;
}

void ImageCache::insert(const std::string& key, std::shared_ptr<const RenderedImage> image) {
    const size_t size = image->bytes.size() + key.size();
    std::lock_guard lock(mutex_);
    if (auto it = index_.find(key); it != index_.end()) eraseLocked(it->second);
    if (size > maxBytes_) return;
    while (bytes_ + size > maxBytes_) eraseLocked(std::prev(order_.end()));
    order_.push_front({key, std::move(image), size});
    index_[key] = order_.begin();
    bytes_ += size;
}

void ImageCache::eraseLocked(std::list<Entry>::iterator it) {
    bytes_ -= it->bytes;
    index_.erase(it->key);
    order_.erase(it);
}

size_t ImageCache::bytes() const {
    std::lock_guard lock(mutex_);
    return bytes_;
}

size_t ImageCache::entries() const {
    std::lock_guard lock(mutex_);
    return order_.size();
}

}  // namespace mcvr::server
