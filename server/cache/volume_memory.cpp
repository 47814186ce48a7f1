#include "server/cache/volume_memory.h"

#include <algorithm>

#include "core/volume_io/mapped_volume.h"

namespace mcvr::server {

std::unique_ptr<SlabSource> VolumeMemory::open(const CatalogueVolume& volume,
                                               const VolumeOpenOptions& options) {
    if (!fits(volume.info)) return openVolume(volume.header, options);
    const std::string key = volume.header.string() + "|" + volume.stamp;
    std::shared_ptr<const Held> held = find(key);
    if (!held) held = load(volume, options, key);
    // Negative values without a mapping are refused or clamped by the
    // readers, whose messages name the slice: the files say it best.
    if (options.density.isIdentity() && held->negative) return openVolume(volume.header, options);
    auto values = std::make_unique<InMemoryVolume>(held->info, held->values);
    if (options.density.isIdentity()) return values;
    return std::make_unique<MappedVolume>(std::move(values), options.density,
                                          options.clampNegative);
}

std::shared_ptr<const VolumeMemory::Held> VolumeMemory::find(const std::string& key) {
    std::lock_guard lock(mutex_);
    const auto it =
        std::find_if(held_.begin(), held_.end(),
                     [&](const std::shared_ptr<const Held>& h) { return h->key == key; });
    if (it == held_.end()) return nullptr;
    held_.splice(held_.begin(), held_, it);
    ++metrics_.volumeMemoryHits;
    return held_.front();
}

// Two builds of a volume not yet held may both read it; the second one's
// copy replaces the first, which its readers keep while they need it.
std::shared_ptr<const VolumeMemory::Held> VolumeMemory::load(const CatalogueVolume& volume,
                                                             const VolumeOpenOptions& options,
                                                             const std::string& key) {
    const auto source = openVolumeValues(volume.header, options);
    std::unique_ptr<InMemoryVolume> all = readAll(*source);
    auto held = std::make_shared<Held>();
    held->key = key;
    held->info = source->info();
    const std::span<const float> v = all->samples();
    held->negative = std::any_of(v.begin(), v.end(), [](float x) { return x < 0.0f; });
    held->values = all->shared();
    ++metrics_.volumeMemoryReads;
    keep(held);
    return held;
}

void VolumeMemory::keep(std::shared_ptr<const Held> held) {
    std::lock_guard lock(mutex_);
    for (auto it = held_.begin(); it != held_.end();)
        if ((*it)->key == held->key) {
            heldBytes_ -= (*it)->bytes();
            it = held_.erase(it);
        } else {
            ++it;
        }
    heldBytes_ += held->bytes();
    held_.push_front(std::move(held));
    while (heldBytes_ > budget_ && held_.size() > 1) {
        heldBytes_ -= held_.back()->bytes();
        held_.pop_back();
    }
    metrics_.volumeMemoryBytes = heldBytes_;
    metrics_.volumeMemoryVolumes = held_.size();
}

}  // namespace mcvr::server
