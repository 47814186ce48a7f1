#include "server/catalogue/volume_hash_cache.h"

#include <unistd.h>

#include <fstream>

#include <nlohmann/json.hpp>

namespace mcvr::server {
namespace fs = std::filesystem;

VolumeHashCache::VolumeHashCache(fs::path file) : file_(std::move(file)) {
    load();
}

void VolumeHashCache::load() {
    std::ifstream in(file_);
    if (!in) return;
    try {
        const nlohmann::json j = nlohmann::json::parse(in);
        for (const auto& [path, e] : j.at("volumes").items())
            entries_[path] = {e.at("stamp").get<std::string>(), e.at("hash").get<std::string>()};
    } catch (const nlohmann::json::exception&) {
        entries_.clear();
    }
}

void VolumeHashCache::save() const {
    nlohmann::json j = {{"volumes", nlohmann::json::object()}};
    for (const auto& [path, e] : entries_)
        j["volumes"][path] = {{"stamp", e.stamp}, {"hash", e.hash}};
    const fs::path tmp = file_.string() + ".tmp-" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << j.dump(2) << "\n";
        if (!out) {
            std::error_code ec;
            fs::remove(tmp, ec);
            return;  // a cache that cannot be saved still works in memory
        }
    }
    std::error_code ec;
    fs::rename(tmp, file_, ec);
    if (ec) fs::remove(tmp, ec);
}

std::optional<std::string> VolumeHashCache::find(const CatalogueVolume& volume) {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(volume.files.front().string());
    if (it == entries_.end() || it->second.stamp != volume.stamp) return std::nullopt;
    return it->second.hash;
}

void VolumeHashCache::store(const CatalogueVolume& volume, const std::string& hash) {
    std::lock_guard lock(mutex_);
    entries_[volume.files.front().string()] = {volume.stamp, hash};
    save();
}

}  // namespace mcvr::server
