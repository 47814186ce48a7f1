#pragma once
// Where a volume's samples are stored and how: the result of parsing a header
// (NRRD, MetaImage) or of a layout given on the command line (headerless raw).
// Readers only parse; StreamVolume turns a layout into slabs of floats.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/volume/volume_info.h"

namespace mcvr {

/// How the sample bytes are stored in each file.
enum class DataEncoding {
    Raw,      ///< plain bytes
    Deflate,  ///< a gzip or zlib stream (zlib tells them apart by their header)
};

/// One file's share of the samples (a volume may be split over several files).
struct DataSegment {
    std::filesystem::path file;
    int64_t offset = 0;       ///< first byte after an attached header, 0 for a data file
    int64_t lineSkip = 0;     ///< text lines of the file skipped after `offset`
    int64_t fileSkip = 0;     ///< bytes of the file skipped after the lines; -1: data ends the file
    int64_t decodedSkip = 0;  ///< bytes of decompressed data discarded before the samples
    int64_t bytes = 0;        ///< sample bytes this segment holds
};

/// Geometry, storage type and the files that hold a volume's samples.
struct DataLayout {
    VolumeInfo info;
    DataEncoding encoding = DataEncoding::Raw;
    bool bigEndian = false;
    std::vector<DataSegment> segments;
    /// What promised the layout, for messages: "header" or, for headerless
    /// raw data, the command-line options that gave it.
    std::string describedBy = "header";
};

/// A segment whose start in its file is known: offsets, skipped lines and a
/// skip of -1 resolved against the file itself.
struct ResolvedSegment {
    std::filesystem::path file;
    int64_t start = 0;        ///< byte of the file where the (possibly compressed) data begins
    int64_t decodedSkip = 0;  ///< as in DataSegment
    int64_t bytes = 0;        ///< as in DataSegment
};

/// Largest number of voxels a volume may have (2^40, 4 TiB of floats): a cap
/// on sizes read from a file, checked before anything is allocated.
inline constexpr int64_t kMaxVoxels = int64_t(1) << 40;

/// Throws VolumeError unless every size is positive, the voxel count is at
/// most kMaxVoxels and every spacing is positive and finite.
void checkGeometry(const VolumeInfo& info);

/// "256x256x128 uint8 = 8388608 bytes": the data size a header promises.
std::string describeLayout(const VolumeInfo& info);

/// Checks the layout (geometry, segment sizes adding up to the samples) and
/// resolves each segment's start. For raw data it checks each file's size
/// against what the header says, so a short or long file fails before any
/// read; for compressed data, that the compressed bytes can decompress to
/// that many (deflate expands at most 1032 times), so a truncated stream
/// cannot make a reader allocate for a volume it does not hold. A skip past
/// the end of a file is refused. Throws VolumeError naming the header and
/// the data file.
std::vector<ResolvedSegment> resolveSegments(const DataLayout& layout);

}  // namespace mcvr
