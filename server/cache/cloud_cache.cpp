#include "server/cache/cloud_cache.h"

#include <algorithm>
#include <set>
#include <utility>

#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/sampling/preprocess.h"
#include "core/sampling/residual_choice.h"
#include "core/sampling/residual_preprocess.h"
#include "core/shading/normal_pass.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
#include "server/cache/file_lock.h"
#include "server/catalogue/folder_paths.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using State = CloudStatus::State;

namespace {

// A failed job is reported to the clients that ask within this time, then
// forgotten, so that the next request tries again.
constexpr auto kFailureMemory = std::chrono::seconds(10);
// Clouds made ahead are looked for at most this often.
constexpr auto kIndexInterval = std::chrono::seconds(1);

}  // namespace

/// One background job: a build (hash the volume if needed, use a file
/// found for the hash or draw the cloud), or a check of a file found for a
/// hash. Every field but the constant ones is guarded by the cache's mutex.
struct CloudCache::Job {
    std::string key;
    bool checkOnly = false;
    std::optional<CatalogueVolume> volume;
    protocol::CloudParams params;
    std::string volumeHash;
    /// The slice masses of the pass that hashed the volume, when this job
    /// made it: the build then skips its own first pass over the volume.
    /// That pass reads through the job's density mapping (openOptions), so
    /// they are the masses of the densities the build samples.
    std::optional<SliceMasses> scan;
    std::string hash;
    State state = State::Building;
    std::string phase = "queued";
    double progress = 0.0;
    std::string error;
    bool queued = true;
    bool counted = false;   ///< against --max-clouds-per-volume
    uint64_t reserved = 0;  ///< bytes of the budget held for its file
    Clock::time_point started = Clock::now();
    Clock::time_point finished{};
};

std::string stateName(State state) {
    switch (state) {
        case State::Missing:
            return "missing";
        case State::Building:
            return "building";
        case State::Ready:
            return "ready";
        case State::Failed:
            return "failed";
    }
    return "unknown";
}

CloudCache::CloudCache(Options options, VolumeHashCache& hashes, CacheMetrics& metrics,
                       ServerLog& log)
    : options_(std::move(options)),
      hashes_(hashes),
      metrics_(metrics),
      log_(log),
      budget_(options_.cacheDir, options_.maxBytes, metrics, log),
      volumes_(options_.volumeMemoryBytes, metrics),
      queue_(options_.workers, options_.queueLimit) {
    std::error_code ec;
    for (const char* sub : {"clouds", "locks"}) {
        fs::create_directories(options_.cacheDir / sub, ec);
        if (ec)
            throw Error("--cache " + options_.cacheDir.string() + ": cannot create " + sub +
                        "/: " + ec.message() + " (give a writable folder)");
    }
    for (const fs::path& folder : {options_.cacheDir, options_.dataDir})
        for (std::string& s : folderSpellings(folder)) privateFolders_.push_back(std::move(s));
    // Longest first, so that a folder inside the other is taken out whole.
    std::sort(privateFolders_.begin(), privateFolders_.end(),
              [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
    for (protocol::CloudParams& p : options_.serverClouds) p = protocol::rounded(p);
    options_.serverClouds.push_back(protocol::rounded(protocol::CloudParams{}));
    std::lock_guard lock(mutex_);
    budget_.makeRoom(budget_.scan(), 0);  // a budget lowered since the last run
}

std::string CloudCache::forClients(std::string_view message) const {
    return relativeToFolders(message, privateFolders_);
}

CloudCache::~CloudCache() {
    stop();
}

bool CloudCache::isHash(std::string_view text) {
    if (text.size() != 32) return false;
    for (char c : text)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    return true;
}

fs::path CloudCache::cloudPath(const std::string& hash) const {
    return options_.cacheDir / "clouds" / (hash + ".mcpc");
}

CloudStatus CloudCache::statusOf(const Job& job) const {
    CloudStatus s;
    s.state = job.state;
    s.phase = job.state == State::Building ? job.phase : "";
    s.progress = job.progress;
    s.hash = job.hash;
    s.error = job.error;
    return s;
}

std::optional<CloudFile> CloudCache::verifiedLocked(const std::string& hash) {
    auto it = verified_.find(hash);
    if (it == verified_.end()) return std::nullopt;
    const auto now = stampOf(it->second.path);
    if (!now || *now != it->second.stamp) {  // rewritten or removed: check it again
        verified_.erase(it);
        return std::nullopt;
    }
    return it->second;
}

std::shared_ptr<CloudCache::Job> CloudCache::submitLocked(std::shared_ptr<Job> job) {
    if (stopping_ || !queue_.trySubmit([this, job] { run(job); })) {
        ++metrics_.jobsRejected;
        HttpError busy(ApiError::Busy, "the preprocessing queue is full (" +
                                           std::to_string(options_.queueLimit) +
                                           " jobs waiting): try again shortly");
        busy.retryAfter = 5;
        throw busy;
    }
    ++metrics_.jobsStarted;
    ++metrics_.jobsQueued;
    jobs_[job->key] = job;
    if (!job->hash.empty()) jobsByHash_[job->hash] = job;
    return job;
}

namespace {

// The header of the cloud `params` names, or none for parameters that no
// cloud of the volume can have (its build then fails and says why).
std::optional<CloudHeader> identityOf(const CatalogueVolume& volume, const std::string& volumeHash,
                                      const protocol::CloudParams& params) {
    try {
        return cloudIdentity(mappedInfo(volume.info, params), volumeHash,
                             preprocessOptions(params, volume.info), params.attributes());
    } catch (const Error&) {
        return std::nullopt;
    }
}

}  // namespace

// Through any density mapping: a window is a view of the volume, which a
// viewer changes as it changes the angle; the disk budget bounds them.
bool CloudCache::isServerCloud(const protocol::CloudParams& params) const {
    protocol::CloudParams unmapped = protocol::rounded(params);
    unmapped.density = {};
    const std::string canonical = unmapped.canonical();
    for (const protocol::CloudParams& p : options_.serverClouds)
        if (p.canonical() == canonical) return true;
    return false;
}

// The volume's clouds in the folder that are not the server's own, and the
// counted builds of it under way.
size_t CloudCache::countedCloudsLocked(const CatalogueVolume& volume,
                                       const std::optional<std::string>& volumeHash,
                                       const std::vector<CachedCloud>& clouds) const {
    size_t n = 0;
    if (volumeHash) {
        std::set<std::string> own;
        for (const protocol::CloudParams& p : options_.serverClouds)
            if (auto identity = identityOf(volume, *volumeHash, p))
                own.insert(identity->contentHash());
        for (const CachedCloud& c : clouds)
            if (c.volumeHash == *volumeHash && !own.count(c.hash)) ++n;
    }
    for (const auto& [key, job] : jobs_)
        if (job->counted && job->state == State::Building && job->volume->header == volume.header)
            ++n;
    return n;
}

// Checks a new build against the limits, evicting to make room for it;
// the bytes to reserve for it. Throws HttpError when it cannot be built.
uint64_t CloudCache::admitLocked(const CatalogueVolume& volume, const protocol::CloudParams& params,
                                 const std::optional<std::string>& volumeHash, CloudQuota quota) {
    const std::vector<CachedCloud> clouds = budget_.scan();
    const size_t limit = options_.maxCloudsPerVolume;
    if (quota == CloudQuota::Counted && limit > 0 && !isServerCloud(params) &&
        countedCloudsLocked(volume, volumeHash, clouds) >= limit) {
        ++metrics_.refusedCloudLimit;
        throw HttpError(ApiError::TooManyClouds,
                        "the volume '" + volume.name + "' already has " + std::to_string(limit) +
                            " clouds built on request, the most --max-clouds-per-volume allows: "
                            "ask for one of them or for the default parameters");
    }
    const auto identity = identityOf(volume, volumeHash.value_or(""), params);
    const uint64_t bytes = identity ? estimatedCloudBytes(*identity) : 0;
    if (!budget_.makeRoom(clouds, reservedBytes_ + bytes)) {
        ++metrics_.refusedBudget;
        throw HttpError(ApiError::CacheFull,
                        "the cloud (about " + std::to_string(bytes >> 20) +
                            " MiB) does not fit the cache's disk budget (--cache-max-gb, " +
                            std::to_string(budget_.maxBytes() >> 20) +
                            " MiB) beside the clouds in use and being built: try again later");
    }
    return bytes;
}

CloudStatus CloudCache::request(const CatalogueVolume& volume, const protocol::CloudParams& params,
                                bool build, CloudQuota quota) {
    const std::optional<std::string> volumeHash = hashes_.find(volume);
    const PreprocessOptions options = preprocessOptions(params, volume.info);
    std::string hash = volumeHash && !params.residual
                           ? cloudIdentity(mappedInfo(volume.info, params), *volumeHash, options,
                                           params.attributes())
                                 .contentHash()
                           : "";
    const std::string key =
        volume.files.front().string() + "|" + volume.stamp + "|" + params.canonical();

    std::lock_guard lock(mutex_);
    if (auto known = residualHashes_.find(key); known != residualHashes_.end())
        hash = known->second;
    if (!hash.empty()) {
        // A build is ready once its job has ended, not when its file is
        // written: until then the job holds the cloud's lock, and the file's
        // URL would answer 503 to the client that was just told it is ready.
        auto running = jobsByHash_.find(hash);
        if (running != jobsByHash_.end()) return statusOf(*running->second);
        if (auto file = verifiedLocked(hash)) {
            CloudStatus ready{State::Ready, "", 1.0, hash, "", file->stamp.size};
            return ready;
        }
    }
    if (auto it = jobs_.find(key); it != jobs_.end()) {
        const Job& job = *it->second;
        if (job.state == State::Building || Clock::now() - job.finished < kFailureMemory)
            return statusOf(job);
        jobs_.erase(it);
    }
    if (!build) return CloudStatus{State::Missing, "", 0.0, hash, "", 0};
    auto job = std::make_shared<Job>();
    job->key = key;
    job->volume = volume;
    job->params = params;
    job->volumeHash = volumeHash.value_or("");
    job->hash = hash;
    const uint64_t bytes = admitLocked(volume, params, volumeHash, quota);
    job->counted = quota == CloudQuota::Counted && !isServerCloud(params);
    submitLocked(job);
    job->reserved = bytes;
    reservedBytes_ += bytes;
    return statusOf(*job);
}

// The verified file of `hash` with its lease, unless an eviction or
// another replica's build holds its lock (then it is being checked).
std::optional<CloudFile> CloudCache::leasedLocked(const std::string& hash) {
    if (!verified_.count(hash)) return std::nullopt;
    auto lease = FileLock::tryShare(options_.cacheDir / "locks" / (hash + ".lock"));
    if (!lease) return std::nullopt;
    auto file = verifiedLocked(hash);  // after the lease: it may have gone before
    if (!file) return std::nullopt;
    file->lease = std::make_shared<const FileLock>(std::move(*lease));
    budget_.touch(hash);
    return file;
}

std::optional<CloudFile> CloudCache::find(const std::string& hash,
                                          std::optional<PendingCloud>* pending) {
    auto mark = [&](std::string volumeHash) {
        if (pending) *pending = PendingCloud{std::move(volumeHash)};
    };
    if (pending) pending->reset();
    std::lock_guard lock(mutex_);
    const bool known = verified_.count(hash) != 0;
    if (auto file = leasedLocked(hash)) return file;
    if (known && verified_.count(hash)) {  // its lock is held: an eviction, a build elsewhere
        mark(verified_.at(hash).volumeHash);
        return std::nullopt;
    }
    if (auto job = jobsByHash_.find(hash); job != jobsByHash_.end()) {
        mark(job->second->volumeHash);
        return std::nullopt;
    }
    indexPremade();
    bool present = fs::exists(cloudPath(hash));
    for (const auto& [path, m] : premade_) present = present || (m.hash == hash && !m.bad);
    if (!present) return std::nullopt;
    auto job = std::make_shared<Job>();
    job->key = "check:" + hash;
    job->checkOnly = true;
    job->hash = hash;
    // Read once, for every request while the check runs.
    job->volumeHash = headerVolumeLocked(hash);
    submitLocked(job);
    mark(job->volumeHash);
    return std::nullopt;
}

// The volume an unchecked file of `hash` says it is drawn from: a header
// read, not a check, which only tells whose tokens are asked before the
// cache says it has the cloud.
std::string CloudCache::headerVolumeLocked(const std::string& hash) {
    for (const auto& [path, m] : premade_)
        if (m.hash == hash && !m.bad) return m.volumeHash;
    try {
        const CloudHeader header = CloudReader(cloudPath(hash)).header();
        if (header.contentHash() == hash) return header.volumeHash;
    } catch (const Error&) {
        // Unreadable: nobody's until its check says otherwise.
    }
    return "";
}

void CloudCache::stop() {
    stopping_ = true;
    queue_.stop();
    std::lock_guard lock(mutex_);
    for (auto& [key, job] : jobs_) {
        if (job->state != State::Building) continue;
        job->state = State::Failed;
        job->error = "the server stopped before the job ran";
        if (job->queued) --metrics_.jobsQueued;
    }
}

void CloudCache::setPhase(Job& job, const char* phase, double progress) {
    std::lock_guard lock(mutex_);
    job.phase = phase;
    job.progress = progress;
}

void CloudCache::run(const std::shared_ptr<Job>& job) {
    {
        std::lock_guard lock(mutex_);
        job->queued = false;
    }
    --metrics_.jobsQueued;
    ++metrics_.jobsRunning;
    log_.event("job_start", {{"job", job->key}});
    try {
        if (stopping_) throw Stopped{};
        if (job->checkOnly)
            useExisting(*job);
        else
            build(*job);
        finish(*job, true, "");
    } catch (const Stopped&) {
        finish(*job, false, "the server is shutting down");
    } catch (const std::exception& e) {
        finish(*job, false, e.what());
    } catch (...) {
        finish(*job, false, "unknown error");
    }
    --metrics_.jobsRunning;
}

void CloudCache::finish(Job& job, bool ok, const std::string& error) {
    double seconds;
    {
        std::lock_guard lock(mutex_);
        job.state = ok ? State::Ready : State::Failed;
        job.error = forClients(error);
        job.finished = Clock::now();
        seconds = std::chrono::duration<double>(job.finished - job.started).count();
        if (ok) job.progress = 1.0;
        auto byHash = jobsByHash_.find(job.hash);
        if (byHash != jobsByHash_.end() && byHash->second.get() == &job) jobsByHash_.erase(byHash);
        // A finished build is found through verified_ from now on; a failed
        // one stays a while so that its clients see why.
        auto byKey = jobs_.find(job.key);
        if ((ok || job.checkOnly) && byKey != jobs_.end() && byKey->second.get() == &job)
            jobs_.erase(byKey);
        reservedBytes_ -= std::exchange(job.reserved, 0);
        // Replicas sharing the folder may each have admitted a build.
        if (ok && !job.checkOnly) budget_.makeRoom(budget_.scan(), reservedBytes_);
    }
    ++(ok ? metrics_.jobsDone : metrics_.jobsFailed);
    if (ok)
        log_.event("job_done", {{"job", job.key}, {"hash", job.hash}, {"seconds", seconds}});
    else
        log_.event("job_failed", {{"job", job.key}, {"error", error}, {"seconds", seconds}});
}

std::string CloudCache::hashVolume(Job& job) {
    setPhase(job, "hash", 0.0);
    const CatalogueVolume& v = *job.volume;
    auto source = volumes_.open(v, openOptions(job.params));
    PreprocessOptions options;
    options.progress = [&](const std::string&, double f) {
        if (stopping_) throw Stopped{};
        setPhase(job, "hash", 0.1 * f);
    };
    // The first pass of every sampler computes the same hash as hashVolume().
    job.scan = scanSliceMasses(*source, options);
    if (stampsOf(v.files) != v.stamp)
        throw Error(v.header.string() + ": the volume's files changed while it was being read; " +
                    "ask for the cloud again");
    hashes_.store(v, job.scan->volumeHash);
    return job.scan->volumeHash;
}

// A residual cloud's identity holds the masses of its residuals, which a
// fit of the coarse grid and a pass over the volume give (the plan); the
// hash is remembered by request key, so that later requests find the file.
// residual=auto plans each K and keeps the plan of fewest bytes, or none
// for the plain cloud, which the build then draws as any plain one.
// Planning reads the volume twice a factor: a volume the build reads from
// its files slab by slab (neither held in memory nor one slab) would be
// read six times more before its first sample, so it gets the plain cloud.
std::string CloudCache::identify(Job& job, const PreprocessOptions& options,
                                 std::optional<ResidualPlan>& plan) {
    const CatalogueVolume& v = *job.volume;
    const bool auto_ = job.params.residual == protocol::CloudParams::kAutoResidual;
    const bool plansAuto =
        volumes_.fits(v.info) || VolumeMemory::bytesOf(v.info) <= options.slabBytes;
    if (job.params.residual && (!auto_ || plansAuto)) return identifyResidual(job, options, plan);
    if (job.volumeHash.empty()) job.volumeHash = hashVolume(job);
    const std::string hash = cloudIdentity(mappedInfo(v.info, job.params), job.volumeHash, options,
                                           job.params.attributes())
                                 .contentHash();
    if (auto_) {
        log_.event("residual_chosen",
                   {{"job", job.key}, {"residual", 0}, {"reason", "read_in_slabs"}});
        std::lock_guard lock(mutex_);
        residualHashes_[job.key] = hash;
    }
    return hash;
}

std::string CloudCache::identifyResidual(Job& job, const PreprocessOptions& options,
                                         std::optional<ResidualPlan>& plan) {
    const CatalogueVolume& v = *job.volume;
    setPhase(job, "fit", 0.0);
    auto source = volumes_.open(v, openOptions(job.params));
    std::string hash, volumeHash;
    if (job.params.residual == protocol::CloudParams::kAutoResidual) {
        ResidualChoice choice = chooseResidualFor(*source, options, job.params.image);
        plan = std::move(choice.plan);
        volumeHash = choice.volumeHash;
        hash = plan ? plan->header.contentHash()
                    : cloudIdentity(mappedInfo(v.info, job.params), volumeHash, options,
                                    job.params.attributes())
                          .contentHash();
        log_.event("residual_chosen", {{"job", job.key},
                                       {"residual", plan ? plan->header.residual->factor : 0},
                                       {"bytes", choice.best().bytes}});
    } else {
        plan = planResidual(*source, options, job.params.residual);
        hash = plan->header.contentHash();
        volumeHash = plan->header.volumeHash;
    }
    if (stampsOf(v.files) != v.stamp)
        throw Error(v.header.string() + ": the volume's files changed while it was being read; " +
                    "ask for the cloud again");
    // As hashVolume() does: the routes know the volume's clouds by it,
    // a guarded volume's residual clouds too.
    hashes_.store(v, volumeHash);
    job.volumeHash = volumeHash;
    std::lock_guard lock(mutex_);
    residualHashes_[job.key] = hash;
    return hash;
}

void CloudCache::build(Job& job) {
    const CatalogueVolume& v = *job.volume;
    PreprocessOptions options = preprocessOptions(job.params, v.info);
    std::optional<ResidualPlan> plan;
    const std::string hash = identify(job, options, plan);
    {
        std::lock_guard lock(mutex_);
        job.hash = hash;
        auto self = jobs_.find(job.key);
        if (self != jobs_.end() && !jobsByHash_.count(hash)) jobsByHash_[hash] = self->second;
    }
    if (useExisting(job)) return;
    setPhase(job, "lock", 0.1);
    const auto held = FileLock::lock(options_.cacheDir / "locks" / (hash + ".lock"), stopping_);
    if (!held) throw Stopped{};
    if (useExisting(job)) return;  // built by another replica while this one waited

    options.progress = [&](const std::string& phase, double f) {
        if (stopping_) throw Stopped{};
        const bool scan = phase == "scan";
        setPhase(job, scan ? "scan" : "sample", scan ? 0.1 + 0.2 * f : 0.3 + 0.6 * f);
    };
    auto source = volumes_.open(v, openOptions(job.params));
    if (plan) return saveBuilt(job, drawResidual(*source, options, std::move(*plan)));
    PointCloud cloud =
        job.scan ? preprocess(*source, options, *job.scan) : preprocess(*source, options);
    job.scan.reset();
    if (job.params.normals) {
        NormalPassOptions pass;
        pass.progress = [&](double) {  // progress stays at 0.9 until "write"
            if (stopping_) throw Stopped{};
            setPhase(job, "normals", 0.9);
        };
        addNormals(cloud, *source, pass);
    }
    saveBuilt(job, {std::move(cloud), std::nullopt});
}

void CloudCache::saveBuilt(Job& job, const BuiltCloud& built) {
    const std::string& hash = job.hash;
    if (built.cloud.header().contentHash() != hash)
        throw Error("internal error: the cloud drawn from " + job.volume->header.string() +
                    " has content hash " + built.cloud.header().contentHash() + ", not the " +
                    hash + " its parameters give");
    const fs::path path = cloudPath(hash);
    const auto progress = [&](uint64_t done, uint64_t total) {
        if (stopping_) throw Stopped{};
        setPhase(job, "write", 0.9 + 0.1 * double(done) / double(std::max<uint64_t>(total, 1)));
    };
    saveCloud(path, built.cloud, progress, built.coarse ? &*built.coarse : nullptr);
    const auto stamp = stampOf(path);
    if (!stamp) throw Error(path.string() + ": written but cannot be read back");
    std::lock_guard lock(mutex_);
    verified_[hash] = {path, *stamp, nullptr, built.cloud.header().volumeHash};
    ++metrics_.cloudsBuilt;
}

bool CloudCache::useExisting(Job& job) {
    std::vector<fs::path> candidates;
    {
        std::lock_guard lock(mutex_);
        if (verifiedLocked(job.hash)) return true;
        indexPremade();
        if (fs::exists(cloudPath(job.hash))) candidates.push_back(cloudPath(job.hash));
        for (const auto& [path, m] : premade_)
            if (m.hash == job.hash && !m.bad) candidates.push_back(path);
    }
    for (const fs::path& path : candidates)
        if (check(job, path)) return true;
    return false;
}

bool CloudCache::check(Job& job, const fs::path& path) {
    setPhase(job, "verify", job.progress);
    const auto before = stampOf(path);
    if (!before) return false;
    std::string volumeHash;
    try {
        CloudReader reader(path);
        volumeHash = reader.header().volumeHash;
        if (reader.header().contentHash() != job.hash)
            throw CloudError(path.string() + ": its header describes the cloud " +
                             reader.header().contentHash() + ", not " + job.hash);
        while (reader.next())
            if (stopping_) throw Stopped{};
        if (reader.truncated()) throw CloudError(reader.warning());
    } catch (const Error& e) {
        ++metrics_.cacheCorrupt;
        const bool ours = path.parent_path() == options_.cacheDir / "clouds";
        log_.event("cache_corrupt", {{"path", path.string()},
                                     {"error", e.what()},
                                     {"action", ours ? "removed; it will be rebuilt" : "ignored"}});
        std::lock_guard lock(mutex_);
        std::error_code ec;
        if (ours)
            fs::remove(path, ec);
        else if (auto it = premade_.find(path); it != premade_.end())
            it->second.bad = true;
        return false;
    }
    if (stampOf(path) != before) return false;  // rewritten while it was read
    std::lock_guard lock(mutex_);
    verified_[job.hash] = {path, *before, nullptr, volumeHash};
    return true;
}

void CloudCache::indexPremade() {
    const auto now = Clock::now();
    if (lastIndex_ != Clock::time_point{} && now - lastIndex_ < kIndexInterval) return;
    lastIndex_ = now;
    std::map<fs::path, Premade> found;
    auto visit = [&](const fs::path& path) {
        if (path.extension() != ".mcpc") return;
        const auto stamp = stampOf(path);
        if (!stamp) return;
        auto old = premade_.find(path);
        if (old != premade_.end() && old->second.stamp == *stamp) {
            found[path] = old->second;
            return;
        }
        Premade m{*stamp, "", "", false};
        try {
            const CloudHeader header = CloudReader(path).header();
            m.hash = header.contentHash();
            m.volumeHash = header.volumeHash;
        } catch (const Error&) {
            // Not a readable cloud: it can never match a hash.
        }
        found[path] = m;
    };
    std::error_code ec;
    for (fs::directory_iterator it(options_.cacheDir, ec), end; !ec && it != end; it.increment(ec))
        visit(it->path());
    for (fs::recursive_directory_iterator
             it(options_.dataDir, fs::directory_options::skip_permission_denied, ec),
         end;
         !ec && it != end; it.increment(ec))
        if (VolumeCatalogue::isInside(options_.dataDir, it->path())) visit(it->path());
    premade_ = std::move(found);
}

}  // namespace mcvr::server
