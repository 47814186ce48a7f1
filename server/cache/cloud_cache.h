#pragma once
// The server's cloud cache: clouds named by their content hash in
// CACHE/clouds/HASH.mcpc, built on first request by background jobs.
//
// - Single flight: requests for the same volume and parameters share one
//   job, and every waiting client sees its phase and progress. Across
//   replicas sharing the folder, a lock file per hash (CACHE/locks/HASH.lock,
//   flock) makes one build it while the others wait and then use its file.
// - Nothing unchecked is served: a file is read through once (every CRC,
//   sample count and content hash) before it is offered, and again whenever
//   its size or modification time changes. A file that fails is removed
//   (or, outside CACHE/clouds, ignored) and the cloud is built anew.
// - Bounded: the clouds it builds fit a disk budget, the least recently
//   used evicted first (CacheBudget), and a client may have only so many
//   parameter sets of one volume built besides the server's own.
// - Clouds made ahead with `mcvr-server preprocess` are used when they lie
//   at the top of the cache folder or anywhere under the data folder, under
//   any name ending in .mcpc: they are found by the content hash in their
//   header.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/sampling/residual_preprocess.h"
#include "server/cache/cache_budget.h"
#include "server/cache/cache_metrics.h"
#include "server/cache/cloud_identity.h"
#include "server/cache/file_lock.h"
#include "server/cache/job_queue.h"
#include "server/cache/volume_memory.h"
#include "server/catalogue/file_stamp.h"
#include "server/catalogue/volume_catalogue.h"
#include "server/catalogue/volume_hash_cache.h"
#include "server/net/server_log.h"

namespace mcvr::server {

/// What the cache can tell about one cloud.
struct CloudStatus {
    enum class State { Missing, Building, Ready, Failed };
    State state = State::Missing;
    /// While building: "queued", "hash", "verify", "lock", "scan", "sample", "write".
    std::string phase;
    double progress = 0.0;  ///< 0..1 while building, 1 once ready
    std::string hash;       ///< the content hash; empty until the volume is hashed
    std::string error;      ///< why the job failed
    uint64_t bytes = 0;     ///< file size once ready
};
std::string stateName(CloudStatus::State state);  ///< "missing", "building", "ready", "failed"

/// A checked cloud file, ready to send.
struct CloudFile {
    std::filesystem::path path;
    FileStamp stamp;
    /// The cloud's lock file held shared: while any copy lives, no replica
    /// evicts the cloud (open the file before letting the last one go).
    std::shared_ptr<const FileLock> lease;
    /// The content hash of the volume it was drawn from (its header's), by
    /// which the routes know whose tokens guard it.
    std::string volumeHash;
};

/// A cloud the cache holds or makes but does not offer yet: its file is
/// being checked, built or evicted.
struct PendingCloud {
    /// The content hash of the volume it is drawn from, as its job or its
    /// file's header tells; empty when neither can (a header that cannot be
    /// read), which makes the cloud nobody's.
    std::string volumeHash;
};

/// Whether a build counts against --max-clouds-per-volume: a client's
/// request does, the server's own clouds (images) and a guarded volume's
/// token holders do not.
enum class CloudQuota { Counted, Exempt };

class CloudCache {
  public:
    struct Options {
        std::filesystem::path cacheDir;  ///< created if missing
        std::filesystem::path dataDir;   ///< canonical; searched for clouds made ahead
        int workers = 1;
        size_t queueLimit = 16;
        uint64_t maxBytes = 0;           ///< disk budget of CACHE/clouds; 0 for none
        size_t maxCloudsPerVolume = 0;   ///< counted clouds of one volume; 0 for no limit
        uint64_t volumeMemoryBytes = 0;  ///< volumes held in memory for builds; 0 for none
        /// Parameters the server itself builds (the routes' default, the
        /// images'): never counted, and always allowed.
        std::vector<protocol::CloudParams> serverClouds;
    };

    /// Creates CACHE/clouds and CACHE/locks; throws Error when it cannot.
    CloudCache(Options options, VolumeHashCache& hashes, CacheMetrics& metrics, ServerLog& log);
    ~CloudCache();  ///< stop()

    /// Describes the cloud of `volume` with `params`; when it is not ready
    /// and `build` is set, starts its job or joins the one running. Throws
    /// HttpError 503 when the job queue is full, 403 too_many_clouds past
    /// the volume's count (a Counted request), 507 cache_full when the
    /// cloud cannot fit the disk budget.
    CloudStatus request(const CatalogueVolume& volume, const protocol::CloudParams& params,
                        bool build, CloudQuota quota);

    /// The checked file of the cloud `hash`, if there is one, held against
    /// eviction, and its use noted. An unchecked file found for it starts a
    /// check and sets `*pending`, and so does one being built or evicted:
    /// the routes tell whose it is before they say it exists.
    std::optional<CloudFile> find(const std::string& hash,
                                  std::optional<PendingCloud>* pending = nullptr);

    /// Ends the jobs: running ones stop at their next progress report,
    /// queued ones are dropped. Returns once every worker has finished.
    void stop();

    const std::filesystem::path& cacheDir() const { return options_.cacheDir; }
    std::filesystem::path cloudPath(const std::string& hash) const;

    /// `message` with the paths under the cache and data folders shown
    /// relative to them, for a client to read (folder_paths.h). The status
    /// of a failed job says why in these words already.
    std::string forClients(std::string_view message) const;

    /// 32 lower-case hex digits, what CloudHeader::contentHash() gives.
    static bool isHash(std::string_view text);

  private:
    struct Job;
    struct Stopped {};

    CloudStatus statusOf(const Job& job) const;
    std::optional<CloudFile> verifiedLocked(const std::string& hash);
    std::shared_ptr<Job> submitLocked(std::shared_ptr<Job> job);
    uint64_t admitLocked(const CatalogueVolume& volume, const protocol::CloudParams& params,
                         const std::optional<std::string>& volumeHash, CloudQuota quota);
    bool isServerCloud(const protocol::CloudParams& params) const;
    size_t countedCloudsLocked(const CatalogueVolume& volume,
                               const std::optional<std::string>& volumeHash,
                               const std::vector<CachedCloud>& clouds) const;
    std::optional<CloudFile> leasedLocked(const std::string& hash);
    void run(const std::shared_ptr<Job>& job);
    /// A cloud drawn and, for a residual one, its coarse grid.
    struct BuiltCloud {
        PointCloud cloud;
        std::optional<CoarseGrid> coarse;
        BuiltCloud(PointCloud c, std::optional<CoarseGrid> g)
            : cloud(std::move(c)), coarse(std::move(g)) {}
        BuiltCloud(ResidualCloud r) : cloud(std::move(r.cloud)), coarse(std::move(r.coarse)) {}
    };

    void build(Job& job);
    std::string identify(Job& job, const PreprocessOptions& options,
                         std::optional<ResidualPlan>& plan);
    void saveBuilt(Job& job, const BuiltCloud& built);
    std::string hashVolume(Job& job);
    bool useExisting(Job& job);
    bool check(Job& job, const std::filesystem::path& path);
    void indexPremade();
    std::string headerVolumeLocked(const std::string& hash);
    void setPhase(Job& job, const char* phase, double progress);
    void finish(Job& job, bool ok, const std::string& error);

    Options options_;
    std::vector<std::string> privateFolders_;  ///< folderSpellings of both folders
    VolumeHashCache& hashes_;
    CacheMetrics& metrics_;
    ServerLog& log_;
    std::atomic<bool> stopping_{false};

    mutable std::mutex mutex_;
    std::map<std::string, std::shared_ptr<Job>> jobs_;        ///< by request key
    std::map<std::string, std::shared_ptr<Job>> jobsByHash_;  ///< once the hash is known
    std::map<std::string, CloudFile> verified_;               ///< by hash
    std::map<std::string, std::string> residualHashes_;       ///< by request key, once fitted
    struct Premade {
        FileStamp stamp;
        std::string hash;        ///< empty when the header could not be read
        std::string volumeHash;  ///< its header's
        bool bad = false;        ///< failed its check with this stamp
    };
    std::map<std::filesystem::path, Premade> premade_;  ///< by path
    std::chrono::steady_clock::time_point lastIndex_{};
    CacheBudget budget_;
    uint64_t reservedBytes_ = 0;  ///< estimated bytes of the builds under way
    VolumeMemory volumes_;        ///< what builds read the volumes through

    JobQueue queue_;  ///< last: its workers stop before the members above go
};

}  // namespace mcvr::server
