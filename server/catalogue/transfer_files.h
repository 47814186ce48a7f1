#pragma once
// The transfer functions a server offers to the `tf` query parameter: files
// NAME.tf.json directly in the data folder, read on each use (they are at
// most 1 MiB), under the same rules as volumes: a safe name, and a file
// that, symlinks resolved, lies inside the folder.

#include <filesystem>
#include <functional>
#include <string>

#include "core/volume/density_mapping.h"

namespace mcvr::server {

class TransferFiles {
  public:
    /// `dataDir` canonical (VolumeCatalogue::root()).
    explicit TransferFiles(std::filesystem::path dataDir) : root_(std::move(dataDir)) {}

    /// The transfer function NAME.tf.json, labelled NAME. Throws Error
    /// naming NAME (never the folder) for a name that is not safe, a file
    /// that is missing or outside the folder, or one that is no transfer
    /// function.
    DensityMapping read(const std::string& name) const;

    /// read() as the query parsers take it (protocol::TransferLookup).
    std::function<DensityMapping(const std::string&)> lookup() const {
        return [files = *this](const std::string& name) { return files.read(name); };
    }

    /// The file name that holds `name`: "NAME.tf.json".
    static std::string fileName(const std::string& name) { return name + ".tf.json"; }

  private:
    std::filesystem::path root_;
};

}  // namespace mcvr::server
