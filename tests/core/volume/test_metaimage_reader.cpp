// MetaImage reading: .mhd with a separate raw or zlib-compressed data file,
// .mha with the data after the header, every ElementType in both byte
// orders, HeaderSize, spacing keys, and errors naming the file and problem.

#include <sstream>

#include <gtest/gtest.h>

#include "core/volume_io/metaimage_reader.h"
#include "core/volume_io/open_volume.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

using test::TempDir;

std::string metType(ScalarType t) {
    switch (t) {
        case ScalarType::UInt8:
            return "MET_UCHAR";
        case ScalarType::Int8:
            return "MET_CHAR";
        case ScalarType::UInt16:
            return "MET_USHORT";
        case ScalarType::Int16:
            return "MET_SHORT";
        case ScalarType::UInt32:
            return "MET_UINT";
        case ScalarType::Int32:
            return "MET_INT";
        case ScalarType::Float32:
            return "MET_FLOAT";
        case ScalarType::Float64:
            return "MET_DOUBLE";
    }
    return "?";
}

std::string header(ScalarType type, const std::string& dims, const std::string& extra,
                   const std::string& dataFile) {
    return "ObjectType = Image\nNDims = 3\nDimSize = " + dims + "\nElementType = " + metType(type) +
           "\n" + extra + "ElementDataFile = " + dataFile + "\n";
}

std::vector<float> readFile(const std::filesystem::path& path, const VolumeOpenOptions& o = {}) {
    auto source = openVolume(path, o);
    return test::readSamples(*source, 2);
}

DataLayout parse(const std::string& text) {
    std::istringstream in(text);
    return parseMetaImageHeader(in, "dir/test.mhd");
}

TEST(MetaImageReader, MhdRawEveryTypeAndByteOrder) {
    TempDir dir;
    const auto values = test::patternValues(5, 3, 4);
    for (ScalarType type : test::allTypes()) {
        for (bool big : {false, true}) {
            SCOPED_TRACE(scalarName(type) + (big ? " big" : " little"));
            test::writeFile(dir / "v.raw", test::encodeSamples(values, type, big));
            const std::string order = big ? "True" : "False";
            test::writeFile(
                dir / "v.mhd",
                header(type, "5 3 4",
                       "ElementSpacing = 0.5 1 2\nElementByteOrderMSB = " + order + "\n", "v.raw"));
            auto source = openVolume(dir / "v.mhd");
            EXPECT_EQ(source->info().type, type);
            EXPECT_EQ(source->info().dims, (std::array<int64_t, 3>{5, 3, 4}));
            EXPECT_EQ(source->info().spacing, glm::dvec3(0.5, 1, 2));
            EXPECT_EQ(source->info().name, "v");
            EXPECT_EQ(test::readSamples(*source, 4), test::asFloats(values));
        }
    }
}

TEST(MetaImageReader, MhdCompressedDataIsAZlibStream) {
    TempDir dir;
    const auto values = test::patternValues(8, 8, 6);
    const std::string bytes = test::encodeSamples(values, ScalarType::Int32, true);
    test::writeFile(dir / "v.zraw", test::zlibBytes(bytes));
    test::writeFile(dir / "v.mhd",
                    header(ScalarType::Int32, "8 8 6",
                           "BinaryData = True\nBinaryDataByteOrderMSB = True\nCompressedData = "
                           "True\nCompressedDataSize = 123\n",
                           "v.zraw"));
    EXPECT_EQ(readFile(dir / "v.mhd"), test::asFloats(values));
}

TEST(MetaImageReader, MhaLocalRawAndCompressed) {
    TempDir dir;
    const auto values = test::patternValues(4, 5, 3);
    const std::string bytes = test::encodeSamples(values, ScalarType::Float32, false);
    test::writeFile(dir / "raw.mha", header(ScalarType::Float32, "4 5 3", "", "LOCAL") + bytes);
    test::writeFile(dir / "z.mha",
                    header(ScalarType::Float32, "4 5 3", "CompressedData = True\n", "LOCAL") +
                        test::zlibBytes(bytes));
    EXPECT_EQ(readFile(dir / "raw.mha"), test::asFloats(values));
    EXPECT_EQ(readFile(dir / "z.mha"), test::asFloats(values));
}

TEST(MetaImageReader, HeaderSizeSkipsBytesAndMinusOneReadsTheEnd) {
    TempDir dir;
    const auto values = test::patternValues(3, 3, 3);
    const std::string bytes = test::encodeSamples(values, ScalarType::UInt16, false);
    test::writeFile(dir / "v.dat", std::string(10, '#') + bytes);
    test::writeFile(dir / "a.mhd",
                    header(ScalarType::UInt16, "3 3 3", "HeaderSize = 10\n", "v.dat"));
    test::writeFile(dir / "b.mhd",
                    header(ScalarType::UInt16, "3 3 3", "HeaderSize = -1\n", "v.dat"));
    EXPECT_EQ(readFile(dir / "a.mhd"), test::asFloats(values));
    EXPECT_EQ(readFile(dir / "b.mhd"), test::asFloats(values));
    // Without the skip the file holds 10 bytes too many.
    test::writeFile(dir / "c.mhd", header(ScalarType::UInt16, "3 3 3", "", "v.dat"));
    test::expectVolumeError([&] { openVolume(dir / "c.mhd"); },
                            {(dir / "c.mhd").string(), "v.dat", "holds 64 bytes", "size mismatch"});
}

TEST(MetaImageReader, ElementSizeIsTheFallbackForSpacing) {
    const std::string base = "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n";
    EXPECT_EQ(parse(base + "ElementSize = 3 4 5\nElementDataFile = x.raw\n").info.spacing,
              glm::dvec3(3, 4, 5));
    EXPECT_EQ(parse(base + "ElementSize = 3 4 5\nElementSpacing = 1 1 0.5\nElementDataFile = x\n")
                  .info.spacing,
              glm::dvec3(1, 1, 0.5));
    EXPECT_EQ(parse(base + "ElementDataFile = x.raw\n").info.spacing, glm::dvec3(1, 1, 1));
}

TEST(MetaImageReader, ListOfSliceFiles) {
    TempDir dir;
    const auto values = test::patternValues(2, 3, 3);
    const std::string bytes = test::encodeSamples(values, ScalarType::UInt8);
    for (int k = 0; k < 3; ++k)
        test::writeFile(dir / ("s" + std::to_string(k)), bytes.substr(size_t(k) * 6, 6));
    test::writeFile(dir / "v.mhd",
                    header(ScalarType::UInt8, "2 3 3", "", "LIST 2D") + "s0\ns1\ns2\n");
    EXPECT_EQ(readFile(dir / "v.mhd"), test::asFloats(values));
}

TEST(MetaImageReader, ErrorsNameTheFileAndTheProblem) {
    const std::string p = "dir/test.mhd";
    const std::string base = "NDims = 3\nDimSize = 2 2 2\n";
    test::expectVolumeError(
        [&] {
            parse(base +
                  "ElementType = MET_UCHAR\nElementNumberOfChannels = 3\n"
                  "ElementDataFile = x\n");
        },
        {p, "ElementNumberOfChannels is 3", "expected 1"});
    test::expectVolumeError([&] { parse(base + "ElementType = MET_LONG\nElementDataFile = x\n"); },
                            {p, "unknown sample type 'MET_LONG'"});
    test::expectVolumeError(
        [] {
            parse("NDims = 4\nDimSize = 2 2 2 2\nElementType = MET_UCHAR\nElementDataFile = x\n");
        },
        {p, "NDims = 4", "only 3-D volumes"});
    test::expectVolumeError([&] { parse(base + "ElementType = MET_UCHAR\n"); },
                            {p, "no 'ElementDataFile = ...' line"});
    test::expectVolumeError([&] { parse(base + "ElementDataFile = x\n"); },
                            {p, "no 'ElementType = ...' line"});
    test::expectVolumeError([] { parse("NRRD0004\ntype: uchar\n"); },
                            {p, "'NRRD0004'", "is this a MetaImage file?"});
    test::expectVolumeError(
        [&] { parse(base + "ElementType = MET_UCHAR\nBinaryData = False\nElementDataFile = x\n"); },
        {p, "BinaryData = False", "not supported"});
    test::expectVolumeError(
        [&] {
            parse(base +
                  "ElementType = MET_UCHAR\nCompressedData = True\nHeaderSize = -1\n"
                  "ElementDataFile = x\n");
        },
        {p, "HeaderSize = -1", "CompressedData"});
    test::expectVolumeError(
        [&] {
            parse(base + "ElementType = MET_UCHAR\nElementSpacing = 1 -1 1\nElementDataFile = x\n");
        },
        {p, "spacing", "positive and finite"});
    test::expectVolumeError(
        [&] {
            parse(base + "ElementType = MET_UCHAR\nCompressedData = maybe\nElementDataFile = x\n");
        },
        {p, "CompressedData", "True or False"});
}

TEST(MetaImageReader, MissingDataFileAndShortData) {
    TempDir dir;
    test::writeFile(dir / "a.mhd", header(ScalarType::UInt8, "4 4 4", "", "gone.raw"));
    test::expectVolumeError([&] { openVolume(dir / "a.mhd"); },
                            {(dir / "a.mhd").string(), "gone.raw", "does not exist"});
    test::writeFile(dir / "b.mha",
                    header(ScalarType::UInt8, "4 4 4", "", "LOCAL") + std::string(60, '\1'));
    test::expectVolumeError(
        [&] { openVolume(dir / "b.mha"); },
        {(dir / "b.mha").string(), "header says 4x4x4 uint8 = 64 bytes", "holds only 60 bytes"});
}

TEST(MetaImageReader, NegativeSampleNamesTheVoxel) {
    TempDir dir;
    std::vector<double> values = test::patternValues(2, 2, 2);
    values[7] = -1.5;  // voxel (1, 1, 1)
    test::writeFile(dir / "v.mha", header(ScalarType::Float64, "2 2 2", "", "LOCAL") +
                                       test::encodeSamples(values, ScalarType::Float64));
    const std::string p = (dir / "v.mha").string();
    test::expectVolumeError([&] { readFile(p); },
                            {p, "sample (1, 1, 1) is -1.5", "--clamp-negative"});
}

}  // namespace
}  // namespace mcvr
