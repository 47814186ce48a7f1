#pragma once
// What the volume file targets (NRRD, MetaImage, NIfTI) share: the input
// written as a volume file in a folder of the process's own, its layout read
// by the format's reader and, when its samples lie in that file itself
// (attached data, the way a hostile upload would carry them), read whole as
// `info` reads it.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <istream>
#include <string>

#include "core/util/error.h"
#include "core/volume/volume_hash.h"
#include "core/volume/volume_stats.h"
#include "core/volume_io/data_layout.h"
#include "core/volume_io/stream_volume.h"

namespace mcvr::fuzz {

using HeaderParser = std::function<DataLayout(std::istream&, const std::filesystem::path&)>;
using LayoutReader = std::function<DataLayout(const std::filesystem::path&)>;

/// A folder for this process's inputs, removed when the process exits.
inline const std::filesystem::path& scratchFolder() {
    static const std::filesystem::path folder = [] {
        const auto p =
            std::filesystem::temp_directory_path() / ("mcvr-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(p);
        std::atexit([] {
            std::error_code ignored;
            std::filesystem::remove_all(scratchFolder(), ignored);
        });
        return p;
    }();
    return folder;
}

inline bool samplesAreAttached(const DataLayout& layout, const std::filesystem::path& file) {
    for (const DataSegment& s : layout.segments)
        if (s.file != file) return false;
    return true;
}

inline void readVolumeFile(const uint8_t* data, size_t size, const std::string& name,
                           const LayoutReader& read) {
    const std::filesystem::path file = scratchFolder() / name;
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        const DataLayout layout = read(file);
        if (!samplesAreAttached(layout, file)) return;
        StreamVolume volume(layout, NegativeSamples::Clamp);
        (void)scanVolume(volume);
        (void)hashVolume(volume);
    } catch (const Error&) {
    }
}

inline void readVolumeFile(const uint8_t* data, size_t size, const std::string& name,
                           const HeaderParser& parse) {
    readVolumeFile(data, size, name, [&](const std::filesystem::path& file) {
        std::ifstream in(file, std::ios::binary);
        return parse(in, file);
    });
}

}  // namespace mcvr::fuzz
