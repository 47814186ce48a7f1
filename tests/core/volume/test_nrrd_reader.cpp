// NRRD reading: attached and detached headers, raw and gzip data, every
// sample type in both byte orders, spacing fields, skips, file lists, and
// an error naming the file and the problem for each kind of bad input.

#include <cmath>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "core/volume_io/nrrd_reader.h"
#include "core/volume_io/open_volume.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

using test::TempDir;

std::string nrrdType(ScalarType t) {
    switch (t) {
        case ScalarType::UInt8:
            return "uchar";
        case ScalarType::Int8:
            return "signed char";
        case ScalarType::UInt16:
            return "ushort";
        case ScalarType::Int16:
            return "short";
        case ScalarType::UInt32:
            return "unsigned int";
        case ScalarType::Int32:
            return "int32";
        case ScalarType::Float32:
            return "float";
        case ScalarType::Float64:
            return "double";
    }
    return "?";
}

std::string header(ScalarType type, const std::string& sizes, const std::string& encoding,
                   bool bigEndian, const std::string& extra = "") {
    return "NRRD0004\n# written by the test\ntype: " + nrrdType(type) +
           "\ndimension: 3\nsizes: " + sizes + "\nencoding: " + encoding +
           "\nendian: " + (bigEndian ? "big" : "little") + "\n" + extra;
}

DataLayout parse(const std::string& text, const std::string& path = "dir/test.nhdr") {
    std::istringstream in(text);
    return parseNrrdHeader(in, path);
}

std::vector<float> readFile(const std::filesystem::path& path, const VolumeOpenOptions& o = {}) {
    auto source = openVolume(path, o);
    return test::readSamples(*source, source->info().dims[2]);
}

TEST(NrrdReader, AttachedRawEveryTypeAndByteOrder) {
    TempDir dir;
    const auto values = test::patternValues(5, 4, 3);
    for (ScalarType type : test::allTypes()) {
        for (bool big : {false, true}) {
            SCOPED_TRACE(scalarName(type) + (big ? " big" : " little"));
            const auto path = dir / "v.nrrd";
            test::writeFile(path, header(type, "5 4 3", "raw", big) + "\n" +
                                      test::encodeSamples(values, type, big));
            auto source = openVolume(path);
            EXPECT_EQ(source->info().type, type);
            EXPECT_EQ(source->info().dims, (std::array<int64_t, 3>{5, 4, 3}));
            EXPECT_EQ(source->info().name, "v");
            EXPECT_EQ(source->info().path, path.string());
            EXPECT_EQ(test::readSamples(*source, 3), test::asFloats(values));
        }
    }
}

TEST(NrrdReader, AttachedGzipEveryType) {
    TempDir dir;
    const auto values = test::patternValues(6, 3, 4);
    for (ScalarType type : test::allTypes()) {
        for (const char* encoding : {"gzip", "gz"}) {
            SCOPED_TRACE(scalarName(type) + " " + encoding);
            const auto path = dir / "v.nrrd";
            test::writeFile(path, header(type, "6 3 4", encoding, true) + "\n" +
                                      test::gzipBytes(test::encodeSamples(values, type, true)));
            EXPECT_EQ(readFile(path), test::asFloats(values));
        }
    }
}

TEST(NrrdReader, DetachedRawAndGzipRelativeToTheHeader) {
    TempDir dir;
    std::filesystem::create_directories(dir / "sub");
    const auto values = test::patternValues(4, 4, 5);
    const std::string bytes = test::encodeSamples(values, ScalarType::UInt16, false);
    test::writeFile(dir / "sub" / "v.raw", bytes);
    test::writeFile(dir / "sub" / "v.raw.gz", test::gzipBytes(bytes));
    test::writeFile(dir / "raw.nhdr",
                    header(ScalarType::UInt16, "4 4 5", "raw", false, "data file: sub/v.raw\n"));
    test::writeFile(dir / "gz.nhdr", header(ScalarType::UInt16, "4 4 5", "gzip", false,
                                            "datafile: ./sub/v.raw.gz\n"));
    EXPECT_EQ(readFile(dir / "raw.nhdr"), test::asFloats(values));
    EXPECT_EQ(readFile(dir / "gz.nhdr"), test::asFloats(values));
}

TEST(NrrdReader, DetachedListAndPatternOfSliceFiles) {
    TempDir dir;
    const auto values = test::patternValues(3, 2, 4);
    const std::string bytes = test::encodeSamples(values, ScalarType::Int16, true);
    std::string list;
    for (int k = 0; k < 4; ++k) {
        const std::string name = "s" + std::to_string(k) + ".gz";
        test::writeFile(dir / name, test::gzipBytes(bytes.substr(size_t(k) * 12, 12)));
        test::writeFile(dir / ("p0" + std::to_string(k + 1) + ".raw"),
                        bytes.substr(size_t(k) * 12, 12));
        list += name + "\n";
    }
    test::writeFile(dir / "list.nhdr",
                    header(ScalarType::Int16, "3 2 4", "gzip", true, "data file: LIST\n" + list));
    test::writeFile(dir / "pattern.nhdr", header(ScalarType::Int16, "3 2 4", "raw", true,
                                                 "data file: p%02d.raw 1 4 1 2\n"));
    EXPECT_EQ(readFile(dir / "list.nhdr"), test::asFloats(values));
    EXPECT_EQ(readFile(dir / "pattern.nhdr"), test::asFloats(values));
}

TEST(NrrdReader, ListWithTheWrongNumberOfFilesIsRefused) {
    test::expectVolumeError(
        [] { parse(header(ScalarType::UInt8, "3 2 4", "raw", false, "data file: LIST\na\nb\n")); },
        {"dir/test.nhdr", "names 2 files", "need 4"});
}

TEST(NrrdReader, EverySpellingOfEveryType) {
    const std::vector<std::pair<std::string, ScalarType>> spellings = {
        {"signed char", ScalarType::Int8},
        {"int8", ScalarType::Int8},
        {"int8_t", ScalarType::Int8},
        {"uchar", ScalarType::UInt8},
        {"unsigned char", ScalarType::UInt8},
        {"uint8", ScalarType::UInt8},
        {"uint8_t", ScalarType::UInt8},
        {"short", ScalarType::Int16},
        {"short int", ScalarType::Int16},
        {"signed short", ScalarType::Int16},
        {"signed short int", ScalarType::Int16},
        {"int16", ScalarType::Int16},
        {"int16_t", ScalarType::Int16},
        {"ushort", ScalarType::UInt16},
        {"unsigned short", ScalarType::UInt16},
        {"unsigned short int", ScalarType::UInt16},
        {"uint16", ScalarType::UInt16},
        {"uint16_t", ScalarType::UInt16},
        {"int", ScalarType::Int32},
        {"signed int", ScalarType::Int32},
        {"int32", ScalarType::Int32},
        {"int32_t", ScalarType::Int32},
        {"uint", ScalarType::UInt32},
        {"unsigned int", ScalarType::UInt32},
        {"uint32", ScalarType::UInt32},
        {"uint32_t", ScalarType::UInt32},
        {"float", ScalarType::Float32},
        {"double", ScalarType::Float64},
    };
    for (const auto& [name, type] : spellings) {
        const auto layout = parse("NRRD0005\ntype: " + name +
                                  "\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nendian: "
                                  "little\ndata file: x.raw\n");
        EXPECT_EQ(layout.info.type, type) << name;
    }
}

TEST(NrrdReader, SpacingsAndSpaceDirections) {
    const std::string base =
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 3 4\nencoding: raw\n"
        "data file: x.raw\n";
    EXPECT_EQ(parse(base + "spacings: 0.5 0.25 2\n").info.spacing, glm::dvec3(0.5, 0.25, 2));
    EXPECT_EQ(parse(base + "spacings: nan 0.25 2\n").info.spacing, glm::dvec3(1, 0.25, 2));
    EXPECT_EQ(
        parse(base + "space: RAS\nspace directions: (0.5,0,0) (0,0.25,0) (0,0,2)\n").info.spacing,
        glm::dvec3(0.5, 0.25, 2));
    // Not axis-aligned: the lengths of the direction vectors.
    const glm::dvec3 rotated =
        parse(base + "space directions: (0,3,4) ( -2, 0, 0 ) (0,0,1.5)\n").info.spacing;
    EXPECT_DOUBLE_EQ(rotated.x, 5.0);
    EXPECT_DOUBLE_EQ(rotated.y, 2.0);
    EXPECT_DOUBLE_EQ(rotated.z, 1.5);
    // 'none' keeps the spacing from elsewhere (or 1).
    EXPECT_EQ(
        parse(base + "spacings: 7 nan nan\nspace directions: none (0,2,0) (0,0,3)\n").info.spacing,
        glm::dvec3(7, 2, 3));
    EXPECT_EQ(parse(base).info.spacing, glm::dvec3(1, 1, 1));
}

TEST(NrrdReader, BadSpacingIsRefused) {
    const std::string base =
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 3 4\nencoding: raw\n"
        "data file: x.raw\n";
    test::expectVolumeError([&] { parse(base + "spacings: 1 0 1\n"); },
                            {"dir/test.nhdr", "spacing", "positive and finite"});
    test::expectVolumeError([&] { parse(base + "spacings: 1 inf 1\n"); },
                            {"dir/test.nhdr", "positive and finite"});
    test::expectVolumeError([&] { parse(base + "spacings: 1 1\n"); },
                            {"dir/test.nhdr", "spacings", "3 numbers"});
    test::expectVolumeError([&] { parse(base + "space directions: (1,0,0) (0,1,0)\n"); },
                            {"dir/test.nhdr", "space directions", "3 vectors"});
}

TEST(NrrdReader, CommentsAndKeyValuePairsAreIgnored) {
    const auto layout = parse(
        "NRRD0004\r\n# a comment: with a colon\r\ntype: uchar\r\nmodality:=CT: head\r\n"
        "dimension: 3\r\nsizes: 2 3 4\r\ncontent: demo\r\nencoding: raw\r\n#x\r\n"
        "data file: x.raw\r\n");
    EXPECT_EQ(layout.info.dims, (std::array<int64_t, 3>{2, 3, 4}));
    ASSERT_EQ(layout.segments.size(), 1u);
    EXPECT_EQ(layout.segments[0].file, std::filesystem::path("dir/x.raw"));
}

TEST(NrrdReader, DimensionTwoIsOneSlice) {
    TempDir dir;
    const auto values = test::patternValues(4, 3, 1);
    test::writeFile(dir / "img.nrrd",
                    "NRRD0001\ntype: uchar\ndimension: 2\nsizes: 4 3\n"
                    "spacings: 0.5 2\nencoding: raw\n\n" +
                        test::encodeSamples(values, ScalarType::UInt8));
    auto source = openVolume(dir / "img.nrrd");
    EXPECT_EQ(source->info().dims, (std::array<int64_t, 3>{4, 3, 1}));
    EXPECT_EQ(source->info().spacing, glm::dvec3(0.5, 2, 1));
    EXPECT_EQ(test::readSamples(*source, 1), test::asFloats(values));
}

TEST(NrrdReader, ByteSkipAndLineSkip) {
    TempDir dir;
    const auto values = test::patternValues(3, 3, 3);
    const std::string bytes = test::encodeSamples(values, ScalarType::Float32, false);
    test::writeFile(dir / "skip.raw", std::string(7, 'x') + bytes);
    test::writeFile(dir / "skip.gz", test::gzipBytes(std::string(5, 'y') + bytes));
    test::writeFile(dir / "lines.raw", "P5\n# text\n" + std::string(2, 'z') + bytes);
    test::writeFile(dir / "end.raw", std::string(11, 'w') + bytes);
    const auto make = [&](const std::string& name, const std::string& enc,
                          const std::string& extra) {
        test::writeFile(dir / name, header(ScalarType::Float32, "3 3 3", enc, false, extra));
        return readFile(dir / name);
    };
    const auto expected = test::asFloats(values);
    EXPECT_EQ(make("a.nhdr", "raw", "data file: skip.raw\nbyte skip: 7\n"), expected);
    // With gzip the skip counts decompressed bytes, as teem does.
    EXPECT_EQ(make("b.nhdr", "gzip", "data file: skip.gz\nbyte skip: 5\n"), expected);
    EXPECT_EQ(make("c.nhdr", "raw", "data file: lines.raw\nline skip: 2\nbyte skip: 2\n"),
              expected);
    // -1: the data are the last bytes of the file.
    EXPECT_EQ(make("d.nhdr", "raw", "data file: end.raw\nbyte skip: -1\n"), expected);
}

TEST(NrrdReader, AttachedSkipsCountFromTheEndOfTheHeader) {
    TempDir dir;
    const auto values = test::patternValues(2, 2, 2);
    test::writeFile(dir / "v.nrrd",
                    header(ScalarType::UInt8, "2 2 2", "raw", false, "byte skip: 3\n") + "\nabc" +
                        test::encodeSamples(values, ScalarType::UInt8));
    EXPECT_EQ(readFile(dir / "v.nrrd"), test::asFloats(values));
}

TEST(NrrdReader, SizeMismatchShortAndLong) {
    TempDir dir;
    const std::string h = header(ScalarType::UInt8, "4 4 2", "raw", false);
    test::writeFile(dir / "short.nrrd", h + "\n" + std::string(31, '\1'));
    test::writeFile(dir / "long.nrrd", h + "\n" + std::string(33, '\1'));
    const std::string s = (dir / "short.nrrd").string(), l = (dir / "long.nrrd").string();
    test::expectVolumeError([&] { openVolume(s); },
                            {s, "header says 4x4x2 uint8 = 32 bytes", "holds only 31 bytes"});
    test::expectVolumeError([&] { openVolume(l); }, {l, "header says 4x4x2 uint8 = 32 bytes",
                                                     "holds 33 bytes", "size mismatch"});
    test::writeFile(dir / "d.raw", std::string(20, '\1'));
    test::writeFile(dir / "d.nhdr", h + "data file: d.raw\n");
    test::expectVolumeError([&] { openVolume(dir / "d.nhdr"); },
                            {(dir / "d.nhdr").string(), "d.raw", "holds only 20 bytes"});
}

TEST(NrrdReader, GzipDataLongerThanTheHeaderSaysIsRefused) {
    TempDir dir;
    test::writeFile(dir / "v.nrrd", header(ScalarType::UInt8, "4 4 2", "gzip", false) + "\n" +
                                        test::gzipBytes(std::string(40, '\1')));
    const std::string p = (dir / "v.nrrd").string();
    test::expectVolumeError(
        [&] { readFile(p); },
        {p, "decompresses to 40 bytes, more than the 32 bytes", "size mismatch"});
}

TEST(NrrdReader, TruncatedGzipNamesTheSliceAndByteCounts) {
    TempDir dir;
    const auto values = test::patternValues(64, 64, 8);
    const std::string gz = test::gzipBytes(test::encodeSamples(values, ScalarType::UInt16, false));
    test::writeFile(dir / "v.raw.gz", gz.substr(0, gz.size() / 2));
    test::writeFile(dir / "v.nhdr",
                    header(ScalarType::UInt16, "64 64 8", "gzip", false, "data file: v.raw.gz\n"));
    const std::string p = (dir / "v.nhdr").string();
    test::expectVolumeError(
        [&] { readFile(p); },
        {p, "ends in slice", "of 8", "header says 64x64x8 uint16 = 65536 bytes", "holds only"});
}

TEST(NrrdReader, CorruptGzipGivesZlibsMessage) {
    TempDir dir;
    const auto values = test::patternValues(16, 16, 4);
    std::string gz = test::gzipBytes(test::encodeSamples(values, ScalarType::UInt8));
    for (size_t i = 20; i < 40; ++i) gz[i] = static_cast<char>(gz[i] ^ 0x5a);
    test::writeFile(dir / "v.nrrd",
                    header(ScalarType::UInt8, "16 16 4", "gzip", false) + "\n" + gz);
    const std::string p = (dir / "v.nrrd").string();
    test::expectVolumeError([&] { readFile(p); }, {p, "corrupt compressed data", "zlib says"});
}

TEST(NrrdReader, WrongGzipChecksumIsCaughtAtTheEndOfTheData) {
    TempDir dir;
    const auto values = test::patternValues(16, 16, 4);
    std::string gz = test::gzipBytes(test::encodeSamples(values, ScalarType::UInt8));
    gz[gz.size() - 7] = static_cast<char>(gz[gz.size() - 7] ^ 0x10);  // in the CRC32
    test::writeFile(dir / "v.nrrd",
                    header(ScalarType::UInt8, "16 16 4", "gzip", false) + "\n" + gz);
    const std::string p = (dir / "v.nrrd").string();
    test::expectVolumeError([&] { readFile(p); }, {p, "incorrect data check"});
}

TEST(NrrdReader, NotGzipAtAllIsCorrupt) {
    TempDir dir;
    test::writeFile(dir / "v.nrrd", header(ScalarType::UInt8, "4 4 2", "gzip", false) + "\n" +
                                        std::string(32, 'q'));
    const std::string p = (dir / "v.nrrd").string();
    test::expectVolumeError([&] { readFile(p); }, {p, "zlib says", "not gzip/zlib data"});
}

TEST(NrrdReader, MissingDataFile) {
    TempDir dir;
    test::writeFile(dir / "v.nhdr",
                    header(ScalarType::UInt8, "4 4 2", "raw", false, "data file: nowhere.raw\n"));
    const std::string p = (dir / "v.nhdr").string();
    test::expectVolumeError([&] { openVolume(p); }, {p, "nowhere.raw", "does not exist"});
}

TEST(NrrdReader, DimensionFourIsRefused) {
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 2 2 2 2\nencoding: raw\n"); },
        {"dir/test.nhdr", "dimension 4", "only 3-D volumes"});
}

TEST(NrrdReader, UnknownTypeIsNamed) {
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: int64\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"); },
        {"dir/test.nhdr", "unknown sample type 'int64'"});
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: block\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"); },
        {"dir/test.nhdr", "'block'"});
}

TEST(NrrdReader, HeaderErrorsNameTheFieldAndTheRemedy) {
    const std::string p = "dir/test.nhdr";
    test::expectVolumeError([] { parse("P5\n2 2\n255\n"); }, {p, "not a NRRD file", "NRRD0001"});
    test::expectVolumeError([] { parse("NRRD0009\n"); }, {p, "not a NRRD file"});
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n"); },
        {p, "bzip2", "not supported", "gzip"});
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n"); },
        {p, "ascii", "not supported"});
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"); },
        {p, "no 'endian:' field", "endian: little"});
    test::expectVolumeError([] { parse("NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n"); },
                            {p, "no 'sizes:' field"});
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 0 2\nencoding: raw\n"); },
        {p, "size 0", "positive"});
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 two\nencoding: raw\n"); },
        {p, "'sizes'", "'two'"});
    test::expectVolumeError(
        [] {
            parse(
                "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2097152 2097152 2097152\n"
                "encoding: raw\n");
        },
        {p, "2^40 voxels"});
    test::expectVolumeError([] { parse("NRRD0004\ntype: uchar\ntype: uchar\ndimension: 3\n"); },
                            {p, "'type' appears twice"});
    test::expectVolumeError(
        [] { parse("NRRD0004\ntype: uchar\ndimension: 3\nthis line is wrong\n"); },
        {p, "'this line is wrong'"});
    test::expectVolumeError(
        [] {
            parse(
                "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n"
                "byte skip: -1\ndata file: x.gz\n");
        },
        {p, "byte skip: -1", "raw"});
    test::expectVolumeError(
        [] {
            parse(
                "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "data file: x%s.raw 1 2 1\n");
        },
        {p, "pattern", "%d"});
}

TEST(NrrdReader, AttachedHeaderWithoutBlankLineOrData) {
    TempDir dir;
    test::writeFile(dir / "v.nrrd", header(ScalarType::UInt8, "2 2 2", "raw", false));
    const std::string p = (dir / "v.nrrd").string();
    test::expectVolumeError([&] { openVolume(p); }, {p, "no 'data file:' field"});
}

TEST(NrrdReader, NegativeSampleIsRefusedUnlessClamped) {
    TempDir dir;
    std::vector<double> values = test::patternValues(4, 3, 2);
    values[1 + 4 * 2 + 12 * 1] = -5;  // voxel (1, 2, 1)
    test::writeFile(dir / "v.nrrd", header(ScalarType::Int16, "4 3 2", "raw", false) + "\n" +
                                        test::encodeSamples(values, ScalarType::Int16));
    const std::string p = (dir / "v.nrrd").string();
    test::expectVolumeError([&] { readFile(p); }, {p, "sample (1, 2, 1) is -5",
                                                   "use --clamp-negative to map negative "
                                                   "values to 0"});
    VolumeOpenOptions clamp;
    clamp.clampNegative = true;
    std::vector<float> expected = test::asFloats(values);
    expected[1 + 4 * 2 + 12 * 1] = 0.0f;
    EXPECT_EQ(readFile(p, clamp), expected);
}

TEST(NrrdReader, NanAndInfinityAreRefusedEvenWhenClamping) {
    TempDir dir;
    VolumeOpenOptions clamp;
    clamp.clampNegative = true;
    for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity(), -HUGE_VAL, 1e300}) {
        std::vector<double> values = test::patternValues(3, 3, 3);
        values[2 + 3 * 0 + 9 * 2] = bad;  // voxel (2, 0, 2)
        const ScalarType type = bad == 1e300 ? ScalarType::Float64 : ScalarType::Float32;
        test::writeFile(dir / "v.nrrd", header(type, "3 3 3", "raw", true) + "\n" +
                                            test::encodeSamples(values, type, true));
        const std::string p = (dir / "v.nrrd").string();
        SCOPED_TRACE(bad);
        for (const VolumeOpenOptions& o : {VolumeOpenOptions{}, clamp})
            test::expectVolumeError([&] { readFile(p, o); },
                                    {p, "sample (2, 0, 2)", "must be finite",
                                     "--clamp-negative maps only negative values"});
    }
}

}  // namespace
}  // namespace mcvr
