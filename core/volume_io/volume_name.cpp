#include "core/volume_io/volume_name.h"

#include <array>

#include "core/volume_io/header_fields.h"

namespace mcvr {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() > suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string volumeExtension(const std::filesystem::path& path) {
    const std::string file = header::lower(path.filename().string());
    for (const char* two : {".raw.gz", ".bin.gz", ".nii.gz"})
        if (endsWith(file, two)) return two;
    return header::lower(path.extension().string());
}

std::string volumeName(const std::filesystem::path& path) {
    std::string name = path.filename().string();
    const std::string ext = volumeExtension(path);
    static const std::array<std::string, 11> known = {".nrrd",   ".nhdr",   ".mhd", ".mha",
                                                      ".nii",    ".nii.gz", ".raw", ".bin",
                                                      ".raw.gz", ".bin.gz", ".gz"};
    for (const std::string& k : known)
        if (ext == k) return name.substr(0, name.size() - k.size());
    return path.stem().string();
}

}  // namespace mcvr
