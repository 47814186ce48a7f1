// Headerless raw volumes and the openVolume entry point: layouts given by
// the caller, gzip-compressed raw files, names and dispatch by extension.

#include <gtest/gtest.h>

#include "core/volume_io/open_volume.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

using test::TempDir;

VolumeOpenOptions rawOptions(std::array<int64_t, 3> dims, ScalarType type, bool big = false,
                             int64_t headerBytes = 0) {
    VolumeOpenOptions o;
    o.raw = RawLayout{dims, type, glm::dvec3(0.5, 1, 2), big, headerBytes};
    return o;
}

TEST(RawReader, EveryTypeAndByteOrder) {
    TempDir dir;
    const auto values = test::patternValues(7, 2, 3);
    for (ScalarType type : test::allTypes()) {
        for (bool big : {false, true}) {
            SCOPED_TRACE(scalarName(type) + (big ? " big" : " little"));
            test::writeFile(dir / "v.raw", test::encodeSamples(values, type, big));
            auto source = openVolume(dir / "v.raw", rawOptions({7, 2, 3}, type, big));
            EXPECT_EQ(source->info().type, type);
            EXPECT_EQ(source->info().spacing, glm::dvec3(0.5, 1, 2));
            EXPECT_EQ(test::readSamples(*source, 2), test::asFloats(values));
        }
    }
}

TEST(RawReader, GzipAndHeaderBytes) {
    TempDir dir;
    const auto values = test::patternValues(5, 5, 5);
    const std::string bytes = test::encodeSamples(values, ScalarType::UInt16, true);
    test::writeFile(dir / "foo.raw.gz", test::gzipBytes(bytes));
    test::writeFile(dir / "bar.gz", test::gzipBytes(std::string(6, 'h') + bytes));
    test::writeFile(dir / "baz.bin", std::string(9, 'h') + bytes);
    auto foo = openVolume(dir / "foo.raw.gz", rawOptions({5, 5, 5}, ScalarType::UInt16, true));
    EXPECT_EQ(foo->info().name, "foo");
    EXPECT_EQ(foo->info().path, (dir / "foo.raw.gz").string());
    EXPECT_EQ(test::readSamples(*foo, 5), test::asFloats(values));
    auto bar = openVolume(dir / "bar.gz", rawOptions({5, 5, 5}, ScalarType::UInt16, true, 6));
    EXPECT_EQ(bar->info().name, "bar");
    EXPECT_EQ(test::readSamples(*bar, 1), test::asFloats(values));
    auto baz = openVolume(dir / "baz.bin", rawOptions({5, 5, 5}, ScalarType::UInt16, true, 9));
    EXPECT_EQ(test::readSamples(*baz, 3), test::asFloats(values));
}

TEST(RawReader, MissingLayoutSaysWhatToGive) {
    TempDir dir;
    for (const char* name : {"v.raw", "v.raw.gz", "v.gz", "v.bin"}) {
        test::writeFile(dir / name, "abcd");
        const std::string p = (dir / name).string();
        test::expectVolumeError([&] { openVolume(p); }, {"headerless raw file " + p +
                                                         " needs --dims, --type and --spacing"});
    }
}

TEST(RawReader, SizeMismatchShortAndLong) {
    TempDir dir;
    test::writeFile(dir / "v.raw", std::string(100, '\1'));
    const std::string p = (dir / "v.raw").string();
    test::expectVolumeError(
        [&] {
            openVolume(p, rawOptions({4, 4, 4}, ScalarType::UInt16));
        },
        {p, "4x4x4 uint16 = 128 bytes", "holds only 100 bytes"});
    test::expectVolumeError(
        [&] {
            openVolume(p, rawOptions({3, 3, 3}, ScalarType::UInt16));
        },
        {p, "3x3x3 uint16 = 54 bytes", "holds 100 bytes", "size mismatch"});
    // A header size explains extra bytes.
    auto ok = openVolume(p, rawOptions({3, 3, 3}, ScalarType::UInt16, false, 46));
    EXPECT_EQ(test::readSamples(*ok, 3).size(), 27u);
}

TEST(RawReader, TruncatedAndCorruptGzip) {
    TempDir dir;
    const auto values = test::patternValues(32, 32, 16);
    const std::string gz = test::gzipBytes(test::encodeSamples(values, ScalarType::UInt8));
    test::writeFile(dir / "cut.raw.gz", gz.substr(0, gz.size() - 30));
    std::string bad = gz;
    bad[gz.size() / 2] = static_cast<char>(bad[gz.size() / 2] ^ 0xff);
    bad[gz.size() / 2 + 1] = static_cast<char>(bad[gz.size() / 2 + 1] ^ 0xff);
    test::writeFile(dir / "bad.raw.gz", bad);
    const auto o = rawOptions({32, 32, 16}, ScalarType::UInt8);
    const std::string cut = (dir / "cut.raw.gz").string();
    test::expectVolumeError([&] { test::readSamples(*openVolume(cut, o), 4); },
                            {cut, "ends in slice", "32x32x16 uint8 = 16384 bytes", "holds only"});
    const std::string b = (dir / "bad.raw.gz").string();
    test::expectVolumeError([&] { test::readSamples(*openVolume(b, o), 4); }, {b, "zlib says"});
}

TEST(RawReader, BadLayoutIsRefused) {
    TempDir dir;
    test::writeFile(dir / "v.raw", std::string(8, '\1'));
    const std::string p = (dir / "v.raw").string();
    test::expectVolumeError(
        [&] {
            openVolume(p, rawOptions({2, -2, 2}, ScalarType::UInt8));
        },
        {p, "size -2", "positive"});
    VolumeOpenOptions o = rawOptions({2, 2, 2}, ScalarType::UInt8);
    o.raw->spacing = glm::dvec3(1, 0, 1);
    test::expectVolumeError([&] { openVolume(p, o); }, {p, "spacing", "positive and finite"});
    EXPECT_THROW(openVolume(p, rawOptions({2, 2, 2}, ScalarType::UInt8, false, -1)), ArgumentError);
}

TEST(OpenVolume, NamesAndDispatch) {
    TempDir dir;
    const std::string bytes(8, '\1');
    test::writeFile(dir / "a.b.nrrd",
                    "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\n"
                    "encoding: raw\n\n" +
                        bytes);
    EXPECT_EQ(openVolume(dir / "a.b.nrrd")->info().name, "a.b");
    test::writeFile(dir / "UP.MHA",
                    "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                    "ElementDataFile = LOCAL\n" +
                        bytes);
    EXPECT_EQ(openVolume(dir / "UP.MHA")->info().name, "UP");
    // An explicit layout reads a file of any other name as raw.
    test::writeFile(dir / "volume.dat", bytes);
    EXPECT_EQ(openVolume(dir / "volume.dat", rawOptions({2, 2, 2}, ScalarType::UInt8))->info().name,
              "volume");
}

TEST(OpenVolume, MissingFileAndUnknownFormat) {
    TempDir dir;
    const std::string missing = (dir / "nothing.nhdr").string();
    test::expectVolumeError([&] { openVolume(missing); }, {missing, "no such file"});
    test::writeFile(dir / "v.vtk", "x");
    const std::string vtk = (dir / "v.vtk").string();
    test::expectVolumeError([&] { openVolume(vtk); }, {vtk, "unknown volume format '.vtk'"});
    test::expectVolumeError([&] { openVolume(dir.path()); },
                            {dir.path().string(), "no DICOM image file"});
}

}  // namespace
}  // namespace mcvr
