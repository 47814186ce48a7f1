#include "core/volume_io/nifti_reader.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>

#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/volume_io/byte_stream.h"
#include "core/volume_io/inflate_stream.h"
#include "core/volume_io/patient_axes.h"
#include "core/volume_io/stream_volume.h"
#include "core/volume_io/volume_name.h"

namespace mcvr {
namespace {

// Where the fields lie in each version (nifti1.h and nifti2.h): NIfTI-2
// widens dims to int64, reals to double and codes to int32.
struct Fields {
    int version;
    size_t bytes, datatype, bitpix, dim, pixdim, voxOffset, sclSlope, sclInter;
    size_t units, qformCode, sformCode, quatern, srow;
};
constexpr Fields kNifti1{1, 348, 70, 72, 40, 76, 108, 112, 116, 123, 252, 254, 256, 280};
constexpr Fields kNifti2{2, 540, 12, 14, 16, 104, 168, 176, 184, 500, 344, 348, 352, 400};

// The header's bytes in the file's byte order.
class Header {
  public:
    Header(std::span<const std::byte> bytes, const Fields& f, bool swap, std::string path)
        : bytes_(bytes), f_(f), swap_(swap), path_(std::move(path)) {}

    template <typename T>
    T at(size_t offset) const {
        std::array<std::byte, sizeof(T)> raw;
        std::memcpy(raw.data(), bytes_.data() + offset, sizeof(T));
        if (swap_) std::reverse(raw.begin(), raw.end());
        return std::bit_cast<T>(raw);
    }
    int64_t integer(size_t offset, int i = 0) const {
        return wide() ? at<int64_t>(offset + 8 * size_t(i)) : at<int16_t>(offset + 2 * size_t(i));
    }
    double real(size_t offset, int i = 0) const {
        return wide() ? at<double>(offset + 8 * size_t(i)) : at<float>(offset + 4 * size_t(i));
    }
    int code(size_t offset) const { return wide() ? at<int32_t>(offset) : at<int16_t>(offset); }
    bool wide() const { return f_.version == 2; }
    const Fields& fields() const { return f_; }
    bool swapped() const { return swap_; }
    const std::string& path() const { return path_; }

    [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
        throw VolumeError(path_ + ": NIfTI-" + std::to_string(f_.version) + " field " + field +
                          " " + problem);
    }

  private:
    std::span<const std::byte> bytes_;
    const Fields& f_;
    bool swap_;
    std::string path_;
};

int32_t sizeofHeader(std::span<const std::byte> bytes, bool swap) {
    std::array<std::byte, 4> raw;
    std::memcpy(raw.data(), bytes.data(), 4);
    if (swap) std::reverse(raw.begin(), raw.end());
    return std::bit_cast<int32_t>(raw);
}

bool magicIs(std::span<const std::byte> bytes, size_t at, std::string_view magic) {
    return std::memcmp(bytes.data() + at, magic.data(), magic.size()) == 0;
}

[[noreturn]] void refusePair(const std::string& path, const char* version) {
    throw VolumeError(path + ": a NIfTI-" + version +
                      " header of a .hdr/.img pair; give the single-file form (.nii or .nii.gz, "
                      "magic n+" +
                      version + ")");
}

Header nifti1(std::span<const std::byte> bytes, bool swap, const std::string& path) {
    if (magicIs(bytes, 344, std::string_view("ni1\0", 4))) refusePair(path, "1");
    if (!magicIs(bytes, 344, std::string_view("n+1\0", 4)))
        throw VolumeError(path + ": NIfTI-1 magic is not \"n+1\": not a NIfTI file");
    return Header(bytes, kNifti1, swap, path);
}

Header nifti2(std::span<const std::byte> bytes, bool swap, const std::string& path) {
    if (bytes.size() < kNifti2.bytes)
        throw VolumeError(path + ": the file ends after " + std::to_string(bytes.size()) +
                          " bytes, inside its NIfTI-2 header of 540 bytes");
    if (magicIs(bytes, 4, std::string_view("ni2\0", 4))) refusePair(path, "2");
    if (!magicIs(bytes, 4, std::string_view("n+2\0\r\n\032\n", 8)))
        throw VolumeError(path + ": NIfTI-2 magic is not \"n+2\": not a NIfTI file");
    return Header(bytes, kNifti2, swap, path);
}

// The version and byte order from sizeof_hdr, and the magic that confirms it.
Header readHeader(std::span<const std::byte> bytes, const std::string& path) {
    if (bytes.size() < kNifti1.bytes)
        throw VolumeError(path + ": the file ends after " + std::to_string(bytes.size()) +
                          " bytes, inside its NIfTI header (348 bytes for NIfTI-1, 540 for -2)");
    for (const bool swap : {false, true}) {
        const int32_t size = sizeofHeader(bytes, swap);
        if (size == int32_t(kNifti1.bytes)) return nifti1(bytes, swap, path);
        if (size == int32_t(kNifti2.bytes)) return nifti2(bytes, swap, path);
    }
    throw VolumeError(path + ": sizeof_hdr is " + std::to_string(sizeofHeader(bytes, false)) +
                      ", expected 348 (NIfTI-1) or 540 (NIfTI-2): not a NIfTI file");
}

ScalarType scalarType(const Header& h) {
    const int code = h.at<int16_t>(h.fields().datatype);
    ScalarType type;
    switch (code) {
        case 2:
            type = ScalarType::UInt8;
            break;
        case 4:
            type = ScalarType::Int16;
            break;
        case 8:
            type = ScalarType::Int32;
            break;
        case 16:
            type = ScalarType::Float32;
            break;
        case 64:
            type = ScalarType::Float64;
            break;
        case 256:
            type = ScalarType::Int8;
            break;
        case 512:
            type = ScalarType::UInt16;
            break;
        case 768:
            type = ScalarType::UInt32;
            break;
        default:
            h.fail("datatype", "is " + std::to_string(code) +
                                   ": expected a scalar type (2, 4, 8, 16, 64, 256, 512 or 768; "
                                   "complex, RGB and 64-bit integer samples are not densities)");
    }
    const int bitpix = h.at<int16_t>(h.fields().bitpix);
    if (bitpix != 8 * scalarBytes(type))
        h.fail("bitpix", "is " + std::to_string(bitpix) + ", but datatype " + std::to_string(code) +
                             " (" + scalarName(type) + ") has " +
                             std::to_string(8 * scalarBytes(type)) + " bits");
    return type;
}

std::array<int64_t, 3> dimensions(const Header& h) {
    const size_t at = h.fields().dim;
    const int64_t rank = h.integer(at);
    if (rank < 1 || rank > 7) h.fail("dim[0]", "is " + std::to_string(rank) + ": expected 1 to 7");
    std::array<int64_t, 3> dims{1, 1, 1};
    for (int a = 0; a < 3 && a < rank; ++a) dims[size_t(a)] = h.integer(at, a + 1);
    for (int a = 4; a <= rank; ++a)
        if (const int64_t n = h.integer(at, a); n != 1)
            h.fail("dim[" + std::to_string(a) + "]", "is " + std::to_string(n) +
                                                         ": the file holds more than one volume "
                                                         "(a time series or vector field); mcvr "
                                                         "renders one 3D volume");
    return dims;
}

// Millimetres per voxel: xyzt_units says metres, millimetres or micrometres
// (unknown units are taken as millimetres).
glm::dvec3 spacing(const Header& h, const std::array<int64_t, 3>& dims) {
    const int units =
        (h.wide() ? h.at<int32_t>(h.fields().units) : int(h.at<uint8_t>(h.fields().units))) & 7;
    const double scale = units == 1 ? 1000.0 : units == 3 ? 0.001 : 1.0;
    glm::dvec3 s{1.0, 1.0, 1.0};
    for (int a = 0; a < 3; ++a) {
        const double d = std::abs(h.real(h.fields().pixdim, a + 1));
        if (dims[size_t(a)] > 1 || d > 0.0) s[a] = d * scale;
    }
    return s;
}

int64_t voxOffset(const Header& h) {
    // NIfTI-2 stores it as an integer, NIfTI-1 as a float.
    const double offset =
        h.wide() ? double(h.at<int64_t>(h.fields().voxOffset)) : h.real(h.fields().voxOffset);
    const double least = double(h.fields().bytes);
    if (!(std::isfinite(offset) && offset >= least && offset == std::floor(offset) &&
          offset < 0x1p62))
        h.fail("vox_offset", "is " + formatNumber(offset) +
                                 ": expected a whole number of at least " + formatNumber(least) +
                                 " (the samples follow the header)");
    return int64_t(offset);
}

// scl_slope 0 (or not a number) means the values are stored unscaled.
Rescale rescale(const Header& h) {
    const double slope = h.real(h.fields().sclSlope), intercept = h.real(h.fields().sclInter);
    if (slope == 0.0 || std::isnan(slope)) return {};
    if (!std::isfinite(slope) || !std::isfinite(intercept))
        h.fail("scl_slope", "is " + formatNumber(slope) + " with scl_inter " +
                                formatNumber(intercept) + ": expected finite numbers");
    return {slope, intercept};
}

// The sform's 3x3 part, rows x, y, z (RAS); fails unless it is invertible.
glm::dmat3 sformAxes(const Header& h) {
    const Fields& f = h.fields();
    double m[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[r][c] = h.real(f.srow, 4 * r + c);
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (!std::isfinite(det) || det == 0.0)
        h.fail("srow_x/y/z", "give a non-invertible sform affine (determinant " +
                                 formatNumber(det) + "): fix the affine, or set sform_code to 0");
    glm::dmat3 axes;
    for (int c = 0; c < 3; ++c) axes[c] = rasToLps({m[0][c], m[1][c], m[2][c]});
    return axes;
}

// The qform's rotation (nifti1.h: quatern_b/c/d, a from the unit norm) with
// the third column flipped when qfac = pixdim[0] is negative.
glm::dmat3 qformAxes(const Header& h) {
    const Fields& f = h.fields();
    const double b = h.real(f.quatern), c = h.real(f.quatern, 1), d = h.real(f.quatern, 2);
    const double norm = b * b + c * c + d * d;
    if (!std::isfinite(norm) || norm > 1.0 + 1e-6) {
        const std::string q = formatNumber(b) + ", " + formatNumber(c) + ", " + formatNumber(d);
        h.fail("quatern_b/c/d", "are " + q +
                                    ", no rotation (b^2 + c^2 + d^2 > 1): fix the qform, or "
                                    "set qform_code to 0");
    }
    const double a = std::sqrt(std::max(0.0, 1.0 - norm));
    const double qfac = h.real(f.pixdim) < 0.0 ? -1.0 : 1.0;
    const double r[3][3] = {
        {a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)},
        {2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)},
        {2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b}};
    glm::dmat3 axes;
    for (int col = 0; col < 3; ++col)
        axes[col] = rasToLps({r[0][col], r[1][col], r[2][col]}) * (col == 2 ? qfac : 1.0);
    return axes;
}

// The sform where there is one (sform_code > 0), else the qform (qform_code
// > 0), else none: the index-aligned world. Both are checked when present.
glm::dmat3 patientAxesOf(const Header& h) {
    const Fields& f = h.fields();
    const bool sform = h.code(f.sformCode) > 0, qform = h.code(f.qformCode) > 0;
    const glm::dmat3 s = sform ? sformAxes(h) : glm::dmat3(1.0);
    const glm::dmat3 q = qform ? qformAxes(h) : glm::dmat3(1.0);
    const glm::dmat3 chosen = sform ? s : q;
    if (!sform && !qform) return chosen;
    return patientAxes({chosen[0], chosen[1], chosen[2]},
                       h.path() + ": NIfTI-" + std::to_string(f.version) +
                           (sform ? " sform (srow_x/y/z)" : " qform"));
}

}  // namespace

DataLayout parseNiftiHeader(std::span<const std::byte> header, const std::filesystem::path& path,
                            bool gzip) {
    const Header h = readHeader(header, path.string());
    DataLayout layout;
    layout.info.path = path.string();
    layout.info.name = volumeName(path);
    layout.info.type = scalarType(h);
    layout.info.dims = dimensions(h);
    layout.info.spacing = spacing(h, layout.info.dims);
    layout.info.rescale = rescale(h);
    layout.info.axes = patientAxesOf(h);
    checkGeometry(layout.info);
    layout.bigEndian = h.swapped() == (std::endian::native == std::endian::little);
    layout.encoding = gzip ? DataEncoding::Deflate : DataEncoding::Raw;
    const int64_t offset = voxOffset(h);
    DataSegment s;
    s.file = path;
    s.offset = gzip ? 0 : offset;
    s.decodedSkip = gzip ? offset : 0;
    s.bytes = layout.info.voxelCount() * scalarBytes(layout.info.type);
    layout.segments.push_back(s);
    return layout;
}

DataLayout readNiftiLayout(const std::filesystem::path& path) {
    const bool gzip = volumeExtension(path) == ".nii.gz";
    std::unique_ptr<ByteStream> in = openFileStream(path.string(), path.string(), 0);
    if (gzip) in = std::make_unique<InflateStream>(std::move(in), path.string());
    std::array<std::byte, kNiftiHeaderBytes> header;
    size_t got = 0;
    while (got < header.size()) {
        const size_t n = in->read(std::span(header).subspan(got));
        if (n == 0) break;
        got += n;
    }
    return parseNiftiHeader(std::span(header).first(got), path, gzip);
}

std::unique_ptr<SlabSource> openNifti(const std::filesystem::path& path,
                                      NegativeSamples negatives) {
    return std::make_unique<StreamVolume>(readNiftiLayout(path), negatives);
}

}  // namespace mcvr
