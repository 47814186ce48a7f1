#include "server/catalogue/volume_catalogue.h"

#include <sys/stat.h>

#include <fstream>
#include <set>

#include "core/util/error.h"
#include "core/volume_io/dicom_series.h"
#include "core/volume_io/metaimage_reader.h"
#include "core/volume_io/nifti_reader.h"
#include "core/volume_io/nrrd_reader.h"
#include "core/volume_io/volume_name.h"

namespace mcvr::server {
namespace fs = std::filesystem;

namespace {

// Headerless raw files are not offered: they do not say their own layout.
// A folder of DICOM slices is one volume, named after the folder.
bool isVolumeHeader(const fs::path& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return isDicomFolder(path);
    const std::string ext = volumeExtension(path);
    return ext == ".nrrd" || ext == ".nhdr" || ext == ".mhd" || ext == ".mha" || ext == ".nii" ||
           ext == ".nii.gz";
}

// A DICOM series as a layout of its slice files: the catalogue only lists
// the files; openVolume reads them.
DataLayout dicomLayout(const fs::path& folder) {
    const DicomSeries series = scanDicomSeries(folder);
    DataLayout layout;
    layout.info = series.info;
    for (const fs::path& file : series.files) layout.segments.push_back({.file = file});
    return layout;
}

DataLayout parseHeader(const fs::path& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return dicomLayout(path);
    const std::string ext = volumeExtension(path);
    if (ext == ".nii" || ext == ".nii.gz") return readNiftiLayout(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw VolumeError(path.string() + ": cannot open the header");
    if (ext == ".nrrd" || ext == ".nhdr") return parseNrrdHeader(in, path);
    return parseMetaImageHeader(in, path);
}

}  // namespace

VolumeCatalogue::VolumeCatalogue(const fs::path& dataDir) {
    std::error_code ec;
    root_ = fs::canonical(dataDir, ec);
    if (ec || !fs::is_directory(root_))
        throw Error("--data " + dataDir.string() + ": not a readable folder (" +
                    (ec ? ec.message() : "not a directory") + ")");
    scan();
    refresher_ = std::thread([this] { refreshLoop(); });
}

VolumeCatalogue::~VolumeCatalogue() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_one();
    refresher_.join();
}

bool VolumeCatalogue::isSafeName(std::string_view name) {
    if (name.empty() || name.size() > 128 || name.front() == '.') return false;
    for (char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
        if (!ok) return false;
    }
    return true;
}

bool VolumeCatalogue::isInside(const fs::path& root, const fs::path& path) {
    std::error_code ec;
    const fs::path resolved = fs::canonical(path, ec);
    if (ec) return false;
    const fs::path relative = resolved.lexically_relative(root);
    return !relative.empty() && *relative.begin() != ".." && relative != ".";
}

VolumeCatalogue::Parsed VolumeCatalogue::parse(const fs::path& header,
                                               const FileStamp& stamp) const {
    Parsed p{stamp, std::nullopt, {}};
    std::error_code ec;
    const std::string name =
        fs::is_directory(header, ec) ? header.filename().string() : volumeName(header);
    if (!isSafeName(name)) {
        p.problem = "the name '" + name + "' has characters a URL name may not hold";
        return p;
    }
    if (!isInside(root_, header)) {
        p.problem = "it resolves to a file outside the data folder";
        return p;
    }
    try {
        const DataLayout layout = parseHeader(header);
        CatalogueVolume v;
        v.name = name;
        v.header = header;
        v.info = layout.info;
        v.info.name = name;
        v.info.path = header.string();
        v.files.push_back(fs::canonical(header));
        for (const DataSegment& s : layout.segments) {
            if (!isInside(root_, s.file)) {
                p.problem = "its data file " + s.file.string() +
                            " is missing or lies outside the data folder";
                return p;
            }
            const fs::path data = fs::canonical(s.file);
            if (data != v.files.back()) v.files.push_back(data);
        }
        p.volume = std::move(v);
    } catch (const Error& e) {
        p.problem = e.what();
    }
    return p;
}

VolumeCatalogue::Listing VolumeCatalogue::rescan() {
    std::map<fs::path, Parsed> parsed;
    std::error_code ec;
    // Symlinked folders are not followed: a link to '/' must not put the
    // whole machine in the catalogue.
    for (fs::recursive_directory_iterator
             it(root_, fs::directory_options::skip_permission_denied, ec),
         end;
         !ec && it != end; it.increment(ec)) {
        const fs::path& path = it->path();
        if (!isVolumeHeader(path)) continue;
        const auto stamp = stampOf(path);
        if (!stamp) continue;
        auto old = parsed_.find(path);
        parsed[path] = old != parsed_.end() && old->second.stamp == *stamp ? std::move(old->second)
                                                                           : parse(path, *stamp);
    }
    parsed_ = std::move(parsed);
    Listing found;
    for (auto& [path, p] : parsed_) {  // sorted by path: the first of equal names wins
        if (!p.volume) {
            found.skipped[path] = p.problem;
            continue;
        }
        CatalogueVolume v = *p.volume;
        const auto stamp = stampsOf(v.files, &v.fileBytes);
        if (stamp) v.stamp = *stamp;
        if (!stamp) {
            found.skipped[path] = "one of its files cannot be read";
        } else if (auto same = found.volumes.find(v.name); same != found.volumes.end()) {
            found.skipped[path] = "another file already has the name '" + v.name +
                                  "': " + same->second.header.string();
        } else {
            found.volumes[v.name] = std::move(v);
        }
    }
    return found;
}

int64_t VolumeCatalogue::rootMtime() const {
    struct stat st {};
    if (::stat(root_.c_str(), &st) != 0) return 0;
    return int64_t(st.st_mtim.tv_sec) * 1000000000 + int64_t(st.st_mtim.tv_nsec);
}

void VolumeCatalogue::scan() {
    std::lock_guard serial(scanMutex_);
    const auto start = Clock::now();
    const int64_t mtime = rootMtime();  // before: a change during the scan is seen next time
    Listing found = rescan();
    found.generation = ++scans_;
    auto listing = std::make_shared<const Listing>(std::move(found));
    std::lock_guard lock(mutex_);
    listing_ = std::move(listing);
    lastScan_ = start;
    lastScanTook_ = Clock::now() - start;
    scannedMtime_ = mtime;
    scanning_ = false;
}

// The listing, scanned again first when it is older than `maxAge` or the
// folder changed since; a scan that took long goes to the refresher thread
// and the listing before it is answered meanwhile.
std::shared_ptr<const VolumeCatalogue::Listing> VolumeCatalogue::current(Clock::duration maxAge) {
    // A scan this fast costs a request less than the answer's own JSON.
    constexpr auto kInlineScan = std::chrono::milliseconds(20);
    const int64_t mtime = rootMtime();
    {
        std::lock_guard lock(mutex_);
        const bool stale = Clock::now() - lastScan_ > maxAge || mtime != scannedMtime_;
        if (!stale || scanning_) return listing_;
        scanning_ = true;
        if (lastScanTook_ > kInlineScan) {
            refreshWanted_ = true;
            wake_.notify_one();
            return listing_;
        }
    }
    scan();
    std::lock_guard lock(mutex_);
    return listing_;
}

void VolumeCatalogue::refreshLoop() {
    std::unique_lock lock(mutex_);
    while (true) {
        wake_.wait(lock, [this] { return refreshWanted_ || stopping_; });
        if (stopping_) return;
        refreshWanted_ = false;
        lock.unlock();
        scan();
        lock.lock();
    }
}

uint64_t VolumeCatalogue::generation() {
    return current(std::chrono::seconds(1))->generation;
}

std::vector<CatalogueVolume> VolumeCatalogue::list() {
    const auto listing = current(std::chrono::seconds(1));
    std::vector<CatalogueVolume> all;
    all.reserve(listing->volumes.size());
    for (const auto& [name, v] : listing->volumes) all.push_back(v);
    return all;
}

std::optional<CatalogueVolume> VolumeCatalogue::find(const std::string& name) {
    auto listing = current(std::chrono::seconds(1));
    // Unknown names look again, but not more often than ten times a
    // second, so that requests for names that do not exist cannot keep the
    // folder busy.
    if (!listing->volumes.count(name)) listing = current(std::chrono::milliseconds(100));
    auto it = listing->volumes.find(name);
    if (it == listing->volumes.end()) return std::nullopt;
    return it->second;
}

std::map<fs::path, std::string> VolumeCatalogue::skipped() {
    scan();
    std::lock_guard lock(mutex_);
    return listing_->skipped;
}

}  // namespace mcvr::server
