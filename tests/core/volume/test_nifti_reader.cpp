// The NIfTI reader on files written here byte by byte: both versions, both
// byte orders, raw and gzip, the file's own rescale, the same samples and
// volume hash as NRRD, and every refusal naming the file and the field.

#include <cstring>

#include <gtest/gtest.h>

#include "core/volume/volume_hash.h"
#include "core/volume_io/nifti_reader.h"
#include "core/volume_io/open_volume.h"
#include "nifti_test_file.h"
#include "volume_test_files.h"

namespace mcvr {
namespace {

using test::expectVolumeError;

using test::kNx;
using test::kNy;
using test::kNz;
using test::NiftiFile;

std::vector<double> ctValues() {
    std::vector<double> v = test::patternValues(kNx, kNy, kNz);
    for (double& x : v) x = x * 18.0 - 1000.0;
    return v;
}

TEST(NiftiReader, EveryVersionOrderAndCompressionGivesTheSamples) {
    test::TempDir dir;
    const std::vector<double> values = test::patternValues(kNx, kNy, kNz);
    for (const int version : {1, 2})
        for (const bool big : {false, true})
            for (const char* name : {"v.nii", "v.nii.gz"}) {
                SCOPED_TRACE(std::to_string(version) + (big ? " big " : " little ") + name);
                NiftiFile f;
                f.version = version;
                f.bigEndian = big;
                const auto path =
                    f.write(dir, name, test::encodeSamples(values, ScalarType::Int16, big));
                auto volume = openVolume(path);
                const VolumeInfo& info = volume->info();
                EXPECT_EQ(info.name, "v");
                EXPECT_EQ(info.dims, (std::array<int64_t, 3>{kNx, kNy, kNz}));
                EXPECT_EQ(info.spacing, glm::dvec3(0.5, 0.75, 2.0));
                EXPECT_EQ(info.type, ScalarType::Int16);
                EXPECT_TRUE(info.rescale.isIdentity());
                for (const int64_t slab : {int64_t(1), int64_t(4), kNz})
                    EXPECT_EQ(test::readSamples(*volume, slab), test::asFloats(values));
            }
}

TEST(NiftiReader, EveryScalarType) {
    test::TempDir dir;
    const std::vector<double> values = test::patternValues(kNx, kNy, kNz);
    const std::vector<std::pair<int16_t, ScalarType>> codes = {
        {2, ScalarType::UInt8},    {4, ScalarType::Int16},    {8, ScalarType::Int32},
        {16, ScalarType::Float32}, {64, ScalarType::Float64}, {256, ScalarType::Int8},
        {512, ScalarType::UInt16}, {768, ScalarType::UInt32}};
    for (const auto& [code, type] : codes) {
        NiftiFile f;
        f.datatype = code;
        f.bitpix = int16_t(8 * scalarBytes(type));
        const auto path = f.write(dir, "t.nii", test::encodeSamples(values, type));
        auto volume = openVolume(path);
        EXPECT_EQ(volume->info().type, type) << code;
        EXPECT_EQ(test::readSamples(*volume, 2), test::asFloats(values)) << code;
    }
}

// An unsigned CT with scl_inter -1024 reads as the Hounsfield units an NRRD
// file of them holds, and hashes the same.
TEST(NiftiReader, TheFilesRescaleGivesTheValuesOfAnNrrd) {
    test::TempDir dir;
    const std::vector<double> hu = ctValues();
    std::vector<double> stored = hu;
    for (double& v : stored) v = (v + 1024.0) / 2.0;
    NiftiFile f;
    f.datatype = 512;
    f.sclSlope = 2.0;
    f.sclInter = -1024.0;
    const auto nii = f.write(dir, "ct.nii.gz", test::encodeSamples(stored, ScalarType::UInt16));
    VolumeOpenOptions keep;
    keep.density = parseWindow("-1000,1000", "--window");
    auto volume = openVolume(nii, keep);
    EXPECT_EQ(volume->info().rescale, (Rescale{2.0, -1024.0}));
    const auto nrrd = dir / "ct.nrrd";
    test::writeFile(nrrd,
                    "NRRD0004\ntype: int16\ndimension: 3\nsizes: 5 4 6\nspacings: 0.5 0.75 "
                    "2\nendian: little\nencoding: raw\n\n" +
                        test::encodeSamples(hu, ScalarType::Int16));
    auto reference = openVolume(nrrd, keep);
    EXPECT_EQ(test::readSamples(*volume, 2), test::readSamples(*reference, 3));
    EXPECT_EQ(hashVolume(*volume), hashVolume(*reference));
    // Without a mapping the negative values are refused, as for any file.
    expectVolumeError([&] { test::readSamples(*openVolume(nii), 2); },
                      {"ct.nii.gz", "non-negative", "--density hu"});
}

TEST(NiftiReader, UnitsAndUnusedAxes) {
    test::TempDir dir;
    NiftiFile f;
    f.units = 1;  // metres
    f.pixdim = {1, 0.0005, 0.00075, 0.002};
    auto volume =
        openVolume(f.write(dir, "m.nii", test::encodeSamples(ctValues(), ScalarType::Int16)));
    EXPECT_NEAR(volume->info().spacing.x, 0.5, 1e-6);  // float pixdim
    EXPECT_NEAR(volume->info().spacing.z, 2.0, 1e-6);
    NiftiFile slice;
    slice.dim = {2, kNx, kNy};
    slice.pixdim = {1, 0.5, 0.5, 0};
    auto flat = openVolume(slice.write(dir, "s.nii", std::string(size_t(kNx * kNy * 2), '\1')));
    EXPECT_EQ(flat->info().dims, (std::array<int64_t, 3>{kNx, kNy, 1}));
    EXPECT_EQ(flat->info().spacing.z, 1.0);
    NiftiFile single = f;
    single.dim = {4, kNx, kNy, kNz, 1};
    EXPECT_NO_THROW(openVolume(
        single.write(dir, "4d.nii", test::encodeSamples(ctValues(), ScalarType::Int16))));
}

TEST(NiftiReader, BadHeadersNameTheFileAndTheField) {
    test::TempDir dir;
    const std::string samples = test::encodeSamples(ctValues(), ScalarType::Int16);
    const auto refused = [&](NiftiFile f, std::initializer_list<std::string> parts) {
        const auto path = f.write(dir, "bad.nii", samples);
        expectVolumeError([&] { openVolume(path); }, parts);
    };
    NiftiFile f;
    f.magic = std::string("ni1\0", 4);
    refused(f, {"bad.nii", ".hdr/.img pair", "single-file"});
    f = {};
    f.version = 2;
    f.magic = "n+3";
    refused(f, {"bad.nii", "NIfTI-2 magic"});
    f = {};
    f.dim = {4, kNx, kNy, kNz, 3};
    refused(f, {"bad.nii", "dim[4]", "is 3", "one 3D volume"});
    f = {};
    f.dim = {0};
    refused(f, {"bad.nii", "dim[0]", "1 to 7"});
    f = {};
    f.datatype = 128;  // RGB
    f.bitpix = 24;
    refused(f, {"bad.nii", "datatype", "128"});
    f = {};
    f.bitpix = 8;
    refused(f, {"bad.nii", "bitpix", "is 8", "16 bits"});
    f = {};
    f.voxOffset = 100;
    refused(f, {"bad.nii", "vox_offset", "is 100", "at least 348"});
    f = {};
    f.version = 2;
    f.sformCode = 1;
    f.srow = {1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0};
    refused(f, {"bad.nii", "NIfTI-2", "non-invertible sform", "determinant 0"});
    f = {};
    f.qformCode = 1;
    f.quatern = {0.9, 0.9, 0};
    refused(f, {"bad.nii", "quatern", "no rotation"});
    f = {};
    f.sclSlope = 1.0;
    f.sclInter = std::numeric_limits<double>::infinity();
    refused(f, {"bad.nii", "scl_slope", "finite"});
    f = {};
    f.pixdim = {1, 0.5, 0, 2};
    refused(f, {"bad.nii", "spacing 0 along axis 1"});
    test::writeFile(dir / "short.nii", std::string(100, '\0'));
    expectVolumeError([&] { openVolume(dir / "short.nii"); },
                      {"short.nii", "ends after 100 bytes"});
    test::writeFile(dir / "zero.nii", std::string(400, '\0'));
    expectVolumeError([&] { openVolume(dir / "zero.nii"); }, {"zero.nii", "sizeof_hdr is 0"});
}

TEST(NiftiReader, TruncatedSamplesNameTheFile) {
    test::TempDir dir;
    const std::string samples = test::encodeSamples(ctValues(), ScalarType::Int16);
    const std::string half = samples.substr(0, samples.size() / 2);
    const NiftiFile f;
    expectVolumeError([&] { openVolume(f.write(dir, "cut.nii", half)); },
                      {"cut.nii", "holds only", "truncated"});
    VolumeOpenOptions hu;
    hu.density.transfer = DensityTransfer::Hounsfield;
    auto packed = openVolume(f.write(dir, "cut.nii.gz", half), hu);
    expectVolumeError([&] { test::readSamples(*packed, kNz); }, {"cut.nii.gz", "holds only"});
}

}  // namespace
}  // namespace mcvr
