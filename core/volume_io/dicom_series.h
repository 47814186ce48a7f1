#pragma once
// A DICOM series as a volume: a folder of single-frame slice files, read
// header by header (GDCM) and put in order along the slice normal. This is
// the geometry pass; DicomVolume reads the pixel data slab by slab.

#include <filesystem>
#include <string>
#include <vector>

#include "core/volume/volume_info.h"

namespace mcvr {

/// The slices of one series and what every one of them shares.
struct DicomSeries {
    /// dims (columns, rows, slices), spacing (Pixel Spacing and the distance
    /// between Image Positions along the normal), the stored type (Bits
    /// Allocated, Pixel Representation), Rescale Slope and Intercept, and
    /// the patient axes (Image Orientation (Patient): row, column, normal).
    VolumeInfo info;
    /// The slice files, sorted by Image Position (Patient) along the normal.
    std::vector<std::filesystem::path> files;
};

/// Reads the headers of every file in `folder` (not its sub-folders;
/// hidden files, and files that are no DICOM image and not named .dcm, are
/// passed over) and puts the slices in order. Throws VolumeError naming the
/// folder, the files and the remedy for: no slice at all, two series
/// (Series Instance UID), a multi-frame file, a colour image, slices with
/// different rows, columns, bits, spacing, orientation or rescale, a slice
/// without Image Position or Orientation (Patient), two slices at one
/// position, missing slices (a gap of about a whole number of spacings),
/// uneven spacing, and slices not stacked along their normal (gantry tilt).
DicomSeries scanDicomSeries(const std::filesystem::path& folder);

/// Whether `folder` looks like a DICOM series: it holds a file named .dcm,
/// or one of its first regular files has the DICOM magic "DICM" at byte 128.
bool isDicomFolder(const std::filesystem::path& folder);

}  // namespace mcvr
