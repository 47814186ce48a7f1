#pragma once
// The size and modification time of a file: cheap to read, and different
// once the file is rewritten. The server keys what it remembers about files
// (parsed headers, volume hashes, verified clouds) by stamps, so it never
// hashes or checks a file twice and never trusts a file that changed.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace mcvr::server {

struct FileStamp {
    uint64_t size = 0;
    int64_t mtimeNs = 0;

    bool operator==(const FileStamp&) const = default;
    /// "SIZE:MTIME_NS", for keys that join several files.
    std::string text() const;
};

/// The stamp of `path` (symlinks followed); nullopt when it cannot be read.
std::optional<FileStamp> stampOf(const std::filesystem::path& path);

/// The stamps of several files joined ("S:M;S:M;"), with their total size
/// in `*bytes` when given; nullopt when one of them cannot be read.
std::optional<std::string> stampsOf(const std::vector<std::filesystem::path>& files,
                                    uint64_t* bytes = nullptr);

}  // namespace mcvr::server
