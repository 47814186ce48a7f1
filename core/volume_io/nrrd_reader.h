#pragma once
// Reader of NRRD volumes (NRRD0001 to NRRD0005, teem's format): attached
// headers (.nrrd, data after the blank line) and detached ones (.nhdr naming
// one data file, a LIST of them, or a numbered pattern), raw or gzip data.
// "space directions" give the spacing by their lengths and, in a patient
// space (LPS, RAS or LAS), the volume's axes (VolumeInfo::axes, in LPS).

#include <filesystem>
#include <istream>
#include <memory>

#include "core/volume/slab_source.h"
#include "core/volume_io/data_layout.h"

namespace mcvr {

/// Parses the header in `in` (positioned at the magic) of the file
/// `headerPath`, which messages name and data file names are relative to.
/// For an attached header, `in` must be that file opened in binary mode, so
/// that its position after the header is where the data starts. Throws
/// VolumeError on anything it cannot read, naming the field and the remedy.
DataLayout parseNrrdHeader(std::istream& in, const std::filesystem::path& headerPath);

/// Opens a .nrrd or .nhdr file for slab reading.
std::unique_ptr<SlabSource> openNrrd(const std::filesystem::path& path, NegativeSamples negatives);

}  // namespace mcvr
