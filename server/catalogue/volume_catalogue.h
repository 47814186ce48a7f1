#pragma once
// The volumes a server offers: every readable volume file under the data
// folder, by name (its file name without extension, volumeName()). Only
// names of letters, digits, '.', '_' and '-' are offered, and only files
// whose every byte (header and data files, symlinks resolved) lies inside
// the folder, so that no request can reach a file outside it.

#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/volume/volume_info.h"
#include "server/catalogue/file_stamp.h"

namespace mcvr::server {

/// One volume of the catalogue.
struct CatalogueVolume {
    std::string name;
    std::filesystem::path header;              ///< the file the name comes from
    std::vector<std::filesystem::path> files;  ///< header and data files, canonical
    VolumeInfo info;
    uint64_t fileBytes = 0;  ///< all its files together
    /// Stamps of all its files: changes whenever any of them is rewritten.
    std::string stamp;
};

class VolumeCatalogue {
  public:
    /// Throws Error when `dataDir` is not a readable folder.
    explicit VolumeCatalogue(const std::filesystem::path& dataDir);

    /// Every volume, by name, after a rescan of the folder (headers are
    /// parsed again only when their file changed).
    std::vector<CatalogueVolume> list();
    /// The volume called `name`; rescans when the last scan is more than a
    /// second old, or a tenth of a second for a name it does not know.
    std::optional<CatalogueVolume> find(const std::string& name);
    /// Files that look like volumes but are not offered, with the reason
    /// (unsafe name, outside the folder, unreadable header, duplicate name).
    std::map<std::filesystem::path, std::string> skipped();

    /// The data folder, canonical.
    const std::filesystem::path& root() const { return root_; }

    /// A name a URL may carry: 1 to 128 of [A-Za-z0-9._-], not starting with '.'.
    static bool isSafeName(std::string_view name);
    /// Whether `path`, with every symlink resolved, lies inside `root`
    /// (canonical). False for paths that do not exist.
    static bool isInside(const std::filesystem::path& root, const std::filesystem::path& path);

  private:
    struct Parsed {
        FileStamp stamp;
        std::optional<CatalogueVolume> volume;
        std::string problem;
    };
    void rescan();
    Parsed parse(const std::filesystem::path& header, const FileStamp& stamp) const;

    std::filesystem::path root_;
    std::mutex mutex_;
    std::map<std::filesystem::path, Parsed> parsed_;
    std::map<std::string, CatalogueVolume> volumes_;
    std::map<std::filesystem::path, std::string> skipped_;
    std::chrono::steady_clock::time_point lastScan_{};
};

}  // namespace mcvr::server
