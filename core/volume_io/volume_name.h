#pragma once
// The short name a volume goes by in messages, caches and output files.

#include <filesystem>
#include <string>

namespace mcvr {

/// The file name without its volume extensions: "engine" for engine.nhdr,
/// "foo" for foo.raw.gz, "a.b" for a.b.nrrd.
std::string volumeName(const std::filesystem::path& path);

/// The lower-case volume extension of `path`: ".nrrd", ".nhdr", ".mhd",
/// ".mha", ".nii", ".nii.gz", ".raw", ".bin", ".raw.gz", ".bin.gz", ".gz", or
/// whatever the last extension is for other files.
std::string volumeExtension(const std::filesystem::path& path);

}  // namespace mcvr
