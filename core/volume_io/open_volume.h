#pragma once
// The one entry point that opens any volume file the project reads, chosen
// by its extension: NRRD (.nrrd, .nhdr), MetaImage (.mhd, .mha), NIfTI
// (.nii, .nii.gz), a folder of DICOM slices (one series) and headerless raw
// (.raw, .bin, .raw.gz, .gz) with a layout from the caller.

#include <filesystem>
#include <memory>
#include <optional>

#include "core/volume/slab_source.h"
#include "core/volume_io/raw_reader.h"

namespace mcvr {

/// How to read a volume beyond what its file says.
struct VolumeOpenOptions {
    /// The layout of a headerless raw file (required for one, else ignored).
    std::optional<RawLayout> raw;
    /// Map negative samples to 0 instead of refusing the file.
    bool clampNegative = false;
    /// How the file's values become densities, applied as slabs are read
    /// (a MappedVolume); none by default.
    DensityMapping density;
};

/// Opens `path` for slab reading. VolumeInfo::name is the file name without
/// its extensions (a DICOM folder's name) and VolumeInfo::path the path as
/// given. Throws VolumeError
/// for a missing or unreadable file, an unknown extension, or a raw file
/// without options.raw, and ArgumentError for a density mapping that cannot
/// be used.
std::unique_ptr<SlabSource> openVolume(const std::filesystem::path& path,
                                       const VolumeOpenOptions& options = {});

/// The file's values as openVolume reads them before a density mapping,
/// negative ones kept: what a server holds in memory to map again and again.
std::unique_ptr<SlabSource> openVolumeValues(const std::filesystem::path& path,
                                             const VolumeOpenOptions& options = {});

}  // namespace mcvr
