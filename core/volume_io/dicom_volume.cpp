#include "core/volume_io/dicom_volume.h"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <fstream>
#include <string_view>

#include <gdcmImage.h>
#include <gdcmImageReader.h>

#include "core/util/error.h"
#include "core/volume_io/sample_decoder.h"

namespace mcvr {
namespace {

// Whether the uncompressed Pixel Data element of `file` runs past the end
// of the file: GDCM reads a short one with a warning and no error. The
// element is looked for near the end of the file, where writers put it:
// its tag, in explicit VR its OB or OW, and a length of `bytes` (or one
// more, the padding of an odd length). Not found, nothing is claimed.
bool pixelDataTruncated(const std::string& file, size_t bytes, bool implicit) {
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    const auto size = static_cast<int64_t>(in.tellg());
    const int64_t tail = std::min<int64_t>(size, int64_t(bytes) + 4096);
    std::string end(size_t(tail), '\0');
    if (!in || !in.seekg(size - tail) || !in.read(end.data(), tail)) return false;
    const std::string_view tag("\xe0\x7f\x10\x00", 4);
    const size_t header = implicit ? 8 : 12;
    for (size_t at = end.rfind(tag); at != std::string::npos && at + header <= end.size();
         at = at == 0 ? std::string::npos : end.rfind(tag, at - 1)) {
        if (!implicit && end.compare(at + 4, 2, "OW") != 0 && end.compare(at + 4, 2, "OB") != 0)
            continue;
        uint32_t length = 0;
        std::memcpy(&length, end.data() + at + header - 4, 4);
        if (length == bytes || length == bytes + 1) return at + header + length > end.size();
    }
    return false;
}

}  // namespace

DicomVolume::DicomVolume(DicomSeries series, NegativeSamples negatives)
    : series_(std::move(series)), negatives_(negatives) {}

int64_t DicomVolume::read(int64_t slices, std::span<float> out) {
    const VolumeInfo& info = series_.info;
    const int64_t n = std::min(slices, info.dims[2] - nextSlice_);
    if (n <= 0) return 0;
    assert(out.size() >= size_t(n * info.sliceVoxels()));
    for (int64_t k = 0; k < n; ++k)
        decodeSlice(nextSlice_ + k,
                    out.subspan(size_t(k * info.sliceVoxels()), size_t(info.sliceVoxels())));
    nextSlice_ += n;
    return n;
}

void DicomVolume::decodeSlice(int64_t k, std::span<float> out) {
    const VolumeInfo& info = series_.info;
    const std::string file = series_.files[size_t(k)].string();
    const std::string slice = info.path + ": slice " + std::to_string(k) + " of " +
                              std::to_string(info.dims[2]) + " (" + file + ")";
    gdcm::ImageReader reader;
    reader.SetFileName(file.c_str());
    const bool read = reader.Read();
    const gdcm::TransferSyntax syntax = reader.GetFile().GetHeader().GetDataSetTransferSyntax();
    const gdcm::Image& image = reader.GetImage();
    const size_t expected = size_t(info.sliceVoxels()) * size_t(scalarBytes(info.type));
    pixels_.resize(expected);
    const bool truncated = !syntax.IsEncapsulated() && !syntax.IsEncoded() &&
                           syntax != gdcm::TransferSyntax::ExplicitVRBigEndian &&
                           pixelDataTruncated(file, expected, syntax.IsImplicit());
    const bool decoded = !truncated && read && image.GetBufferLength() == expected &&
                         image.GetBuffer(pixels_.data());
    if (!decoded && syntax.IsEncapsulated())
        throw VolumeError(slice + ": GDCM cannot decode its pixel data (transfer syntax " +
                          (syntax.GetString() ? syntax.GetString() : "unknown") +
                          "): the compressed data is damaged or truncated, or GDCM lacks its "
                          "codec; convert the file to an uncompressed one (gdcmconv --raw)");
    if (!decoded)
        throw VolumeError(slice + ": its pixel data is truncated or damaged: " +
                          std::to_string(info.dims[0]) + "x" + std::to_string(info.dims[1]) + " " +
                          scalarName(info.type) + " samples take " + std::to_string(expected) +
                          " bytes, which GDCM cannot read from it; replace it with an intact copy");
    decodeSamples(std::as_bytes(std::span(pixels_)), info.type, false, out);
    if (!info.rescale.isIdentity()) rescaleSamples(out, info.rescale);
    checkSamples(out, info, k * info.sliceVoxels(), negatives_);
}

std::unique_ptr<SlabSource> openDicomSeries(const std::filesystem::path& folder,
                                            NegativeSamples negatives) {
    return std::make_unique<DicomVolume>(scanDicomSeries(folder), negatives);
}

}  // namespace mcvr
