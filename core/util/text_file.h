#pragma once
// Files that appear complete or not at all: a name for a temporary file
// beside the target, and a text file written there and renamed into place.

#include <filesystem>
#include <string_view>

namespace mcvr {

/// ".STEM.tmpNNNN.EXT" in the folder of `path`: the same file system, so
/// that the rename is atomic, and the same extension, for writers that
/// choose the format by it.
std::filesystem::path temporaryBeside(const std::filesystem::path& path);

/// Writes `text` to `path` through a temporary file renamed at the end.
/// Throws Error naming the file and the reason when it cannot.
void writeTextFile(const std::filesystem::path& path, std::string_view text);

}  // namespace mcvr
