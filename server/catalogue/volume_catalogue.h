#pragma once
// The volumes a server offers: every readable volume file under the data
// folder, by name (its file name without extension, volumeName()). Only
// names of letters, digits, '.', '_' and '-' are offered, and only files
// whose every byte (header and data files, symlinks resolved) lies inside
// the folder, so that no request can reach a file outside it.
//
// Requests read a listing kept from the last scan of the folder. It is
// scanned again when it is a second old, at once when the folder's own
// modification time changes, and for a name it does not know when a
// tenth of a second old; one scan runs at a time, and requests that come
// meanwhile read the listing before it. A scan that took long runs on the
// catalogue's own thread, so that no request waits for it.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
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
    /// Scans the folder once. Throws Error when `dataDir` is not a readable folder.
    explicit VolumeCatalogue(const std::filesystem::path& dataDir);
    ~VolumeCatalogue();
    VolumeCatalogue(const VolumeCatalogue&) = delete;
    VolumeCatalogue& operator=(const VolumeCatalogue&) = delete;

    /// Every volume, by name (headers are parsed again only when their
    /// file changed).
    std::vector<CatalogueVolume> list();
    /// The volume called `name`.
    std::optional<CatalogueVolume> find(const std::string& name);
    /// Files that look like volumes but are not offered, with the reason
    /// (unsafe name, outside the folder, unreadable header, duplicate
    /// name), after a scan that this call waits for.
    std::map<std::filesystem::path, std::string> skipped();
    /// The listing requests are answered from now, by a number that every
    /// scan makes new: what is made from a listing may be kept until it changes.
    uint64_t generation();
    /// Scans of the folder so far.
    uint64_t scans() const { return scans_.load(); }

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
    /// What one scan found.
    struct Listing {
        std::map<std::string, CatalogueVolume> volumes;
        std::map<std::filesystem::path, std::string> skipped;
        uint64_t generation = 0;
    };
    using Clock = std::chrono::steady_clock;

    std::shared_ptr<const Listing> current(Clock::duration maxAge);
    void scan();
    Listing rescan();
    void refreshLoop();
    Parsed parse(const std::filesystem::path& header, const FileStamp& stamp) const;
    int64_t rootMtime() const;

    std::filesystem::path root_;
    std::mutex scanMutex_;                            ///< one scan at a time
    std::map<std::filesystem::path, Parsed> parsed_;  ///< under scanMutex_
    std::atomic<uint64_t> scans_{0};

    std::mutex mutex_;  ///< guards the members below
    std::shared_ptr<const Listing> listing_;
    Clock::time_point lastScan_{};
    Clock::duration lastScanTook_{};
    int64_t scannedMtime_ = 0;  ///< the folder's, when the last scan began
    bool scanning_ = false;
    bool refreshWanted_ = false;
    bool stopping_ = false;
    std::condition_variable wake_;
    std::thread refresher_;
};

}  // namespace mcvr::server
