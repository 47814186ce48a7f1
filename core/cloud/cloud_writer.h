#pragma once
// Writing a point cloud as an .mcpc file (layout in cloud_format.h). A file
// on disk appears only when it is complete: a failed or interrupted save
// leaves no partial file and keeps any earlier file of that name as it was.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <ostream>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"

namespace mcvr {

struct CoarseGrid;

/// Called after each chunk with the samples written so far and in all.
using CloudProgress = std::function<void(uint64_t done, uint64_t total)>;

/// The file header: magic, version, JSON length, JSON, JSON CRC. Validates
/// the header as a reader would, so a cloud that could not be read back is
/// never written; throws CloudError naming the bad field.
std::vector<uint8_t> encodeFileHeader(const CloudHeader& header);

/// Writes the whole cloud to `out`: the file header, for a residual cloud
/// its coarse grid `coarse` (coarse_section.h), then its chunks in
/// generation order. Throws CloudError if the header is invalid, a residual
/// cloud comes without its grid or a plain one with a grid, or the stream
/// fails; exceptions from `progress` pass through.
void writeCloud(std::ostream& out, const PointCloud& cloud, const CloudProgress& progress = {},
                const CoarseGrid* coarse = nullptr);

/// Writes the cloud to `path` through a temporary file in the same folder
/// ("NAME.tmp-XXXXXXXX"), flushed to disk and renamed onto `path` once
/// complete. On any failure, including an exception from `progress`, the
/// temporary file is removed and an existing file at `path` is untouched.
/// Throws CloudError naming the file and the operating system's reason.
void saveCloud(const std::filesystem::path& path, const PointCloud& cloud,
               const CloudProgress& progress = {}, const CoarseGrid* coarse = nullptr);

}  // namespace mcvr
