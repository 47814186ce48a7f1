#include "core/volume_io/open_volume.h"

#include <system_error>

#include "core/util/error.h"
#include "core/volume_io/dicom_volume.h"
#include "core/volume_io/mapped_volume.h"
#include "core/volume_io/metaimage_reader.h"
#include "core/volume_io/nifti_reader.h"
#include "core/volume_io/nrrd_reader.h"
#include "core/volume_io/volume_name.h"

namespace mcvr {
namespace {

bool isRawExtension(const std::string& ext) {
    return ext == ".raw" || ext == ".bin" || ext == ".raw.gz" || ext == ".bin.gz" || ext == ".gz";
}

void checkReadable(const std::filesystem::path& path) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) throw VolumeError(path.string() + ": no such file");
    if (!std::filesystem::is_regular_file(status))
        throw VolumeError(path.string() +
                          ": not a regular file (a volume is one file, or a "
                          "header that names its data files)");
}

std::unique_ptr<SlabSource> openFile(const std::filesystem::path& path,
                                     const VolumeOpenOptions& options, NegativeSamples negatives) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) return openDicomSeries(path, negatives);
    checkReadable(path);
    const std::string ext = volumeExtension(path);
    if (ext == ".dcm")
        throw VolumeError(path.string() +
                          ": one DICOM slice; a DICOM volume is the folder of its series' "
                          "slice files: give the folder " +
                          path.parent_path().string());
    if (ext == ".nrrd" || ext == ".nhdr") return openNrrd(path, negatives);
    if (ext == ".mhd" || ext == ".mha") return openMetaImage(path, negatives);
    if (ext == ".nii" || ext == ".nii.gz") return openNifti(path, negatives);
    if (options.raw) return openRaw(path, *options.raw, negatives);
    if (isRawExtension(ext))
        throw VolumeError(path.string() + ": headerless raw file " + path.string() +
                          " needs --dims, --type and --spacing (its sizes, sample type and "
                          "voxel spacing)");
    throw VolumeError(path.string() + ": unknown volume format '" + ext +
                      "': expected .nrrd, .nhdr, .mhd, .mha, .nii, .nii.gz, or a headerless .raw, "
                      ".raw.gz, .gz or .bin file with --dims, --type and --spacing");
}

}  // namespace

std::unique_ptr<SlabSource> openVolume(const std::filesystem::path& path,
                                       const VolumeOpenOptions& options) {
    if (const std::string why = options.density.problem(); !why.empty())
        throw ArgumentError("density mapping: " + why);
    if (options.density.isIdentity())
        return openFile(path, options,
                        options.clampNegative ? NegativeSamples::Clamp : NegativeSamples::Refuse);
    return std::make_unique<MappedVolume>(openFile(path, options, NegativeSamples::Keep),
                                          options.density, options.clampNegative);
}

std::unique_ptr<SlabSource> openVolumeValues(const std::filesystem::path& path,
                                             const VolumeOpenOptions& options) {
    return openFile(path, options, NegativeSamples::Keep);
}

}  // namespace mcvr
