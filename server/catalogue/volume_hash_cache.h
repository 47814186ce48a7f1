#pragma once
// Remembers each volume's content hash (hashVolume()) by the stamps of its
// files, so that a volume is read through once to hash it, not on every
// cloud request or server start. Kept in memory and in a JSON file in the
// cache folder, which several replicas may share: the file is replaced
// whole (temporary file and rename), so a reader never sees half of it.

#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "server/catalogue/volume_catalogue.h"

namespace mcvr::server {

class VolumeHashCache {
  public:
    /// Loads `file` when it exists; an unreadable or malformed file is
    /// treated as empty (it is only a cache) and replaced on the next store.
    explicit VolumeHashCache(std::filesystem::path file);

    /// The hash of `volume` if it was computed for files with its stamp.
    std::optional<std::string> find(const CatalogueVolume& volume);
    /// Remembers the hash for the volume's current stamp and saves the file.
    void store(const CatalogueVolume& volume, const std::string& hash);

  private:
    struct Entry {
        std::string stamp;
        std::string hash;
    };
    void load();
    void save() const;

    std::filesystem::path file_;
    std::mutex mutex_;
    std::map<std::string, Entry> entries_;  ///< by canonical header path
};

}  // namespace mcvr::server
