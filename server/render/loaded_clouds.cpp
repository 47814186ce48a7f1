#include "server/render/loaded_clouds.h"

#include <optional>

#include "core/cloud/cloud_reader.h"

namespace mcvr::server {

namespace {

LoadedCloud readLoaded(const std::filesystem::path& path) {
    CloudReader reader(path);
    PointCloud cloud = readCloud(reader);
    const std::optional<CoarseGrid>& grid = reader.coarse();
    return {std::move(cloud), grid ? std::make_shared<const CoarseField>(*grid) : nullptr};
}

}  // namespace

std::shared_ptr<const LoadedCloud> LoadedClouds::get(const std::string& hash,
                                                     const std::filesystem::path& path) {
    std::shared_ptr<Entry> entry;
    {
        std::lock_guard lock(mutex_);
        for (auto it = entries_.begin(); it != entries_.end(); ++it)
            if ((*it)->hash == hash) {
                entries_.splice(entries_.begin(), entries_, it);
                entry = *it;
                break;
            }
        if (!entry) {
            entry = std::make_shared<Entry>();
            entry->hash = hash;
            entries_.push_front(entry);
            // An evicted entry lives on in the requests still using it.
            while (entries_.size() > std::max<size_t>(1, maxClouds_)) entries_.pop_back();
        }
    }
    std::lock_guard loading(entry->loading);
    if (!entry->cloud) entry->cloud = std::make_shared<const LoadedCloud>(readLoaded(path));
    return entry->cloud;
}

}  // namespace mcvr::server
