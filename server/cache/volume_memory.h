#pragma once
// Volumes the cloud cache keeps in memory, within a budget of bytes, so that
// a new density mapping of a volume used lately (a new window dragged in the
// viewer) is sampled from memory at the samplers' speed, without reading
// the files again. What is held are the file's values before any mapping,
// as floats; each build maps them as it reads. The least recently used go
// first; a volume larger than the budget is never held and is read from
// its files, slab by slab, as before.

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/volume_io/open_volume.h"
#include "server/cache/cache_metrics.h"
#include "server/catalogue/volume_catalogue.h"

namespace mcvr::server {

class VolumeMemory {
  public:
    /// `budgetBytes` 0 holds nothing; `metrics` counts what is held, read and hit.
    VolumeMemory(uint64_t budgetBytes, CacheMetrics& metrics)
        : budget_(budgetBytes), metrics_(metrics) {
        metrics_.volumeMemoryBudget = budgetBytes;
    }

    /// The source a build reads `volume` through with `options`, as
    /// openVolume gives it: from memory when the volume's values are held,
    /// or read into memory first when they fit the budget, else from its
    /// files. Throws what openVolume throws.
    std::unique_ptr<SlabSource> open(const CatalogueVolume& volume,
                                     const VolumeOpenOptions& options);
    /// Whether a volume of `info` fits the budget, so that open() reads it
    /// from memory after its first read.
    bool fits(const VolumeInfo& info) const {
        return bytesOf(info) != 0 && bytesOf(info) <= budget_;
    }
    /// The bytes a volume of `info` takes held, as floats.
    static uint64_t bytesOf(const VolumeInfo& info) {
        return uint64_t(info.voxelCount()) * sizeof(float);
    }

  private:
    struct Held {
        std::string key;  ///< header path and file stamps
        VolumeInfo info;  ///< the file's, no mapping
        std::shared_ptr<const std::vector<float>> values;
        bool negative = false;  ///< whether any value is below 0
        uint64_t bytes() const { return uint64_t(values->size()) * sizeof(float); }
    };

    std::shared_ptr<const Held> find(const std::string& key);
    std::shared_ptr<const Held> load(const CatalogueVolume& volume,
                                     const VolumeOpenOptions& options, const std::string& key);
    void keep(std::shared_ptr<const Held> held);

    uint64_t budget_;
    CacheMetrics& metrics_;
    std::mutex mutex_;
    std::list<std::shared_ptr<const Held>> held_;  ///< most recently used first
    uint64_t heldBytes_ = 0;
};

}  // namespace mcvr::server
