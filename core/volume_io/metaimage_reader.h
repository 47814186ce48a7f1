#pragma once
// Reader of MetaImage volumes (ITK's format): .mha holds header and data in
// one file (ElementDataFile = LOCAL), .mhd names a separate data file, a LIST
// of them or a numbered pattern; raw or zlib-compressed (CompressedData).

#include <filesystem>
#include <istream>
#include <memory>

#include "core/volume/slab_source.h"
#include "core/volume_io/data_layout.h"

namespace mcvr {

/// Parses the header in `in` of the file `headerPath`, which messages name
/// and data file names are relative to. For ElementDataFile = LOCAL, `in`
/// must be that file opened in binary mode. Throws VolumeError.
DataLayout parseMetaImageHeader(std::istream& in, const std::filesystem::path& headerPath);

/// Opens a .mhd or .mha file for slab reading.
std::unique_ptr<SlabSource> openMetaImage(const std::filesystem::path& path,
                                          NegativeSamples negatives);

}  // namespace mcvr
