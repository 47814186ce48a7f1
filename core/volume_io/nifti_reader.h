#pragma once
// Reader of NIfTI-1 and NIfTI-2 single-file volumes (.nii, and .nii.gz
// compressed whole): the fixed binary header is parsed here into a
// DataLayout, and StreamVolume reads the samples slab by slab, as for NRRD.
//
// A reader of our own rather than libnifti2: the library reads whole
// volumes or subregions into memory, and a subregion of a .nii.gz is found
// by seeking in the gzip stream, which inflates again from the file's start
// for every slab. The header is 348 or 540 bytes at fixed offsets, and the
// samples follow it raw, which the existing slab path already reads.
//
// The file's scl_slope and scl_inter become VolumeInfo::rescale, and its
// orientation (the sform, else the qform; RAS in the file) VolumeInfo::axes
// in LPS. A file with neither keeps the index-aligned world (CONVENTIONS.md).

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>

#include "core/volume/slab_source.h"
#include "core/volume_io/data_layout.h"

namespace mcvr {

/// The most header bytes a parser needs (NIfTI-2's header).
inline constexpr size_t kNiftiHeaderBytes = 540;

/// Parses the first bytes of the file `path` (decompressed when `gzip`; at
/// least the whole header, more is ignored). Throws VolumeError naming the
/// file, the field and what was expected: a header of neither version, a
/// header-and-image pair, more than one volume (dim[4] > 1), an unknown data
/// type, samples inside the header, a broken scale, a non-invertible sform
/// or an invalid qform quaternion.
DataLayout parseNiftiHeader(std::span<const std::byte> header, const std::filesystem::path& path,
                            bool gzip);

/// Reads and parses the header of a .nii or .nii.gz file (as parseNiftiHeader).
DataLayout readNiftiLayout(const std::filesystem::path& path);

/// Opens a .nii or .nii.gz file for slab reading.
std::unique_ptr<SlabSource> openNifti(const std::filesystem::path& path, NegativeSamples negatives);

}  // namespace mcvr
