// SlabReadAhead: the slabs of a pass whose next slab is read on a thread of
// its own are the slabs read() gives, with the values behind them where a
// mapping changes them; an in-memory volume lends its samples; a file that
// ends early fails the pass at the slab it ends in, naming the file.

#include <gtest/gtest.h>

#include "core/volume/slab_read_ahead.h"
#include "core/volume_io/open_volume.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

using test::TempDir;

constexpr int64_t kNx = 9, kNy = 7, kNz = 11, kSlice = kNx * kNy;

// The volume as float slabs of `slices`, through read-ahead; and the
// values behind each when `values` is given.
std::vector<float> readAhead(SlabSource& source, int64_t slices,
                             std::vector<float>* values = nullptr) {
    SlabReadAhead slabs(source, slices);
    std::vector<float> out;
    for (std::span<const float> slab = slabs.next(); !slab.empty(); slab = slabs.next()) {
        EXPECT_EQ(slab.size() % size_t(kSlice), 0u);
        EXPECT_LE(slab.size(), size_t(slices * kSlice));
        out.insert(out.end(), slab.begin(), slab.end());
        if (values)
            values->insert(values->end(), slabs.valuesBehind().begin(), slabs.valuesBehind().end());
    }
    EXPECT_TRUE(slabs.next().empty());
    return out;
}

std::string header(const std::string& type, const std::string& encoding = "raw") {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + std::to_string(kNx) + " " +
           std::to_string(kNy) + " " + std::to_string(kNz) + "\nencoding: " + encoding +
           "\nendian: little\ndata file: v.raw\n";
}

TEST(SlabReadAhead, GivesTheSlabsOfAFileInOrder) {
    TempDir dir;
    const std::vector<double> values = test::patternValues(kNx, kNy, kNz);
    test::writeFile(dir / "v.nhdr", header("uint16"));
    test::writeFile(dir / "v.raw", test::encodeSamples(values, ScalarType::UInt16));
    auto source = openVolume(dir / "v.nhdr");
    for (int64_t slices : {1, 2, 4, 11, 30}) {
        source->rewind();
        std::vector<float> behind;
        EXPECT_EQ(readAhead(*source, slices, &behind), test::asFloats(values)) << slices;
        EXPECT_EQ(behind, test::asFloats(values)) << slices;
    }
}

TEST(SlabReadAhead, KeepsTheValuesBehindMappedDensities) {
    TempDir dir;
    std::vector<double> values = test::patternValues(kNx, kNy, kNz);
    for (double& v : values) v -= 60.0;  // signed: a window maps them
    test::writeFile(dir / "v.nhdr", header("int16"));
    test::writeFile(dir / "v.raw", test::encodeSamples(values, ScalarType::Int16));
    VolumeOpenOptions options;
    options.density.transfer = DensityTransfer::Window;
    options.density.low = -20.0;
    options.density.high = 40.0;
    auto source = openVolume(dir / "v.nhdr", options);
    std::vector<float> behind;
    const std::vector<float> densities = readAhead(*source, 3, &behind);
    ASSERT_EQ(densities.size(), values.size());
    EXPECT_EQ(behind, test::asFloats(values));
    for (size_t n = 0; n < values.size(); ++n)
        ASSERT_EQ(densities[n], float(options.density.map(values[n]))) << n;
}

TEST(SlabReadAhead, LendsTheSamplesOfAnInMemoryVolume) {
    VolumeInfo info;
    info.name = "memory";
    info.dims = {kNx, kNy, kNz};
    InMemoryVolume volume(info, test::asFloats(test::patternValues(kNx, kNy, kNz)));
    SlabReadAhead slabs(volume, 4);
    const float* expected = volume.samples().data();
    for (size_t want : {4, 4, 3}) {
        const std::span<const float> slab = slabs.next();
        ASSERT_EQ(slab.size(), want * size_t(kSlice));
        EXPECT_EQ(slab.data(), expected);
        EXPECT_EQ(slabs.valuesBehind().data(), expected);
        expected += slab.size();
    }
    EXPECT_TRUE(slabs.next().empty());
}

TEST(SlabReadAhead, ATruncatedFileFailsAtTheSlabItEndsIn) {
    TempDir dir;
    const std::vector<double> values = test::patternValues(kNx, kNy, kNz);
    // A raw data file's size is checked when it is opened; a gzip stream
    // that ends early is found only as it is read. Slices 0 to 6 whole,
    // slice 7 cut short.
    test::writeFile(dir / "v.nhdr", header("uint16", "gzip"));
    const std::string bytes = test::encodeSamples(values, ScalarType::UInt16);
    test::writeFile(dir / "v.raw", test::gzipBytes(bytes.substr(0, size_t(2 * (7 * kSlice + 5)))));
    auto source = openVolume(dir / "v.nhdr");
    SlabReadAhead slabs(*source, 2);
    for (int slab = 0; slab < 3; ++slab) ASSERT_EQ(slabs.next().size(), size_t(2 * kSlice));
    try {
        slabs.next();
        FAIL() << "the slab that holds slice 7 was read";
    } catch (const VolumeError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("v.nhdr"), std::string::npos) << message;
        EXPECT_NE(message.find("slice 7"), std::string::npos) << message;
        EXPECT_NE(message.find("truncated"), std::string::npos) << message;
    }
}

}  // namespace
}  // namespace mcvr
