#pragma once
// Reader of headerless raw volumes (.raw, .bin, and gzip-compressed .raw.gz,
// .gz): the layout a header would give comes from the command line instead.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>

#include <glm/vec3.hpp>

#include "core/volume/slab_source.h"
#include "core/volume_io/data_layout.h"

namespace mcvr {

/// What --dims, --type, --spacing, --big-endian and --header-bytes say
/// about a headerless file.
struct RawLayout {
    std::array<int64_t, 3> dims{0, 0, 0};
    ScalarType type = ScalarType::UInt8;
    glm::dvec3 spacing{1, 1, 1};
    bool bigEndian = false;
    /// Bytes before the samples; for a compressed file, counted in the
    /// decompressed data (a gzip file has no uncompressed header bytes).
    int64_t headerBytes = 0;
};

/// The layout of the headerless file `path`; gzip (or zlib) when
/// `compressed`. Throws ArgumentError on a negative header size and
/// VolumeError on bad geometry.
DataLayout rawDataLayout(const std::filesystem::path& path, const RawLayout& raw, bool compressed);

/// Opens a headerless file; compressed when its name ends in .gz.
std::unique_ptr<SlabSource> openRaw(const std::filesystem::path& path, const RawLayout& raw,
                                    NegativeSamples negatives);

}  // namespace mcvr
