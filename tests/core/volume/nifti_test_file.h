#pragma once
// A NIfTI-1 or NIfTI-2 file written byte by byte, for the tests of the
// reader and of the server's catalogue.

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/core/volume/volume_test_files.h"

namespace mcvr::test {

/// The size of the volume NiftiFile describes unless told otherwise.
inline constexpr int64_t kNx = 5, kNy = 4, kNz = 6;

/// A NIfTI header with the fields the reader reads, at the offsets of
/// nifti1.h or nifti2.h, and the samples after it.
struct NiftiFile {
    int version = 1;
    bool bigEndian = false;
    int16_t datatype = 4;  // int16
    int16_t bitpix = 16;
    std::vector<int64_t> dim = {3, kNx, kNy, kNz};
    std::vector<double> pixdim = {1, 0.5, 0.75, 2};
    double voxOffset = -1;  // the header's size plus 4, as writers do
    double sclSlope = 0, sclInter = 0;
    int units = 2;  // millimetres
    int qformCode = 0, sformCode = 0;
    std::vector<double> quatern = {0, 0, 0};
    std::vector<double> srow = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    std::string magic;  // default: the single-file magic of the version

    size_t headerBytes() const { return version == 1 ? 348 : 540; }

    template <typename T>
    void put(std::string& out, size_t at, T v) const {
        std::string bytes;
        test::appendValue(bytes, v, bigEndian);
        out.replace(at, bytes.size(), bytes);
    }
    template <typename Int, typename Real>
    void putFields(std::string& h, size_t dimAt, size_t pixAt, size_t voxAt, size_t sclAt,
                   size_t qAt, size_t srowAt) const {
        for (size_t i = 0; i < dim.size(); ++i) put(h, dimAt + sizeof(Int) * i, Int(dim[i]));
        for (size_t i = 0; i < pixdim.size(); ++i)
            put(h, pixAt + sizeof(Real) * i, Real(pixdim[i]));
        const double offset = voxOffset < 0 ? double(headerBytes() + 4) : voxOffset;
        if (version == 1)
            put(h, voxAt, float(offset));
        else
            put(h, voxAt, int64_t(offset));
        put(h, sclAt, Real(sclSlope));
        put(h, sclAt + sizeof(Real), Real(sclInter));
        for (size_t i = 0; i < 3; ++i) put(h, qAt + sizeof(Real) * i, Real(quatern[i]));
        for (size_t i = 0; i < 12; ++i) put(h, srowAt + sizeof(Real) * i, Real(srow[i]));
    }
    std::string header() const {
        std::string h(headerBytes() + 4, '\0');
        put(h, 0, int32_t(headerBytes()));
        if (version == 1) {
            put(h, 70, datatype);
            put(h, 72, bitpix);
            putFields<int16_t, float>(h, 40, 76, 108, 112, 256, 280);
            h[123] = char(units);
            put(h, 252, int16_t(qformCode));
            put(h, 254, int16_t(sformCode));
            h.replace(344, 4, magic.empty() ? std::string("n+1\0", 4) : magic);
        } else {
            h.replace(4, 8, magic.empty() ? std::string("n+2\0\r\n\032\n", 8) : magic);
            put(h, 12, datatype);
            put(h, 14, bitpix);
            putFields<int64_t, double>(h, 16, 104, 168, 176, 352, 400);
            put(h, 344, int32_t(qformCode));
            put(h, 348, int32_t(sformCode));
            put(h, 500, int32_t(units));
        }
        const double offset = voxOffset < 0 ? double(headerBytes() + 4) : voxOffset;
        h.resize(size_t(std::max(offset, double(h.size()))), '\0');
        return h;
    }
    std::filesystem::path write(const test::TempDir& dir, const std::string& name,
                                const std::string& samples) const {
        const std::string bytes = header() + samples;
        const auto path = dir / name;
        const bool gzip = name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0;
        test::writeFile(path, gzip ? test::gzipBytes(bytes) : bytes);
        return path;
    }
};

}  // namespace mcvr::test
