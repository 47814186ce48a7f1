// The SlabSource contract as the file readers keep it: any slab size gives
// the same samples, rewind starts again, reads past the end return 0,
// readSlices lends an in-memory volume's samples instead of copying them, and a
// large volume is read through a small buffer without being held in memory.

#include <sys/resource.h>

#include <algorithm>

#include <gtest/gtest.h>

#include "core/volume_io/open_volume.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

using test::TempDir;

class SlabInterface : public ::testing::TestWithParam<std::string> {
  protected:
    void SetUp() override {
        values_ = test::patternValues(7, 5, 10);
        const std::string bytes = test::encodeSamples(values_, ScalarType::Int16, true);
        const std::string h = "NRRD0004\ntype: short\ndimension: 3\nsizes: 7 5 10\nendian: big\n";
        test::writeFile(dir_ / "v.nrrd", h + "encoding: raw\n\n" + bytes);
        test::writeFile(dir_ / "v.nhdr", h + "encoding: gzip\ndata file: v.gz\n");
        test::writeFile(dir_ / "v.gz", test::gzipBytes(bytes));
        test::writeFile(dir_ / "v.mha",
                        "NDims = 3\nDimSize = 7 5 10\nElementType = MET_SHORT\n"
                        "ElementByteOrderMSB = True\nCompressedData = True\n"
                        "ElementDataFile = LOCAL\n" +
                            test::zlibBytes(bytes));
    }

    std::unique_ptr<SlabSource> open() { return openVolume(dir_ / GetParam()); }

    TempDir dir_;
    std::vector<double> values_;
};

TEST_P(SlabInterface, EverySlabSizeGivesTheSameSamples) {
    auto source = open();
    const auto expected = test::asFloats(values_);
    for (int64_t slab : {1, 3, 4, 10, 25})
        EXPECT_EQ(test::readSamples(*source, slab), expected) << slab;
}

TEST_P(SlabInterface, RewindAndReadsPastTheEnd) {
    auto source = open();
    const int64_t slice = 7 * 5;
    std::vector<float> buffer(size_t(4 * slice), -1.0f);
    EXPECT_EQ(source->read(0, buffer), 0);
    EXPECT_EQ(source->read(4, buffer), 4);
    EXPECT_EQ(source->read(4, buffer), 4);
    EXPECT_EQ(source->read(4, buffer), 2);  // only 10 slices
    EXPECT_EQ(buffer[size_t(slice)], float(values_[size_t(9 * slice)]));
    EXPECT_EQ(source->read(4, buffer), 0);
    EXPECT_EQ(source->read(1, buffer), 0);
    source->rewind();
    EXPECT_EQ(source->read(4, buffer), 4);
    EXPECT_EQ(buffer[3], float(values_[3]));
    // A partial pass then a rewind: the next full pass is complete.
    source->rewind();
    EXPECT_EQ(test::readSamples(*source, 3), test::asFloats(values_));
}

TEST_P(SlabInterface, ReadSlicesGivesWhatReadGives) {
    // A file is decoded into the buffer: it holds no floats to lend.
    auto source = open();
    EXPECT_TRUE(source->readInPlace(4).empty());
    source->rewind();
    auto memory = readAll(*source);
    source->rewind();
    const int64_t slice = 7 * 5;
    UninitializedVector<float> buffer, unused;
    for (int64_t got : {4, 4, 2, 0}) {
        const std::span<const float> read = readSlices(*source, 4, buffer);
        const std::span<const float> held = readSlices(*memory, 4, unused);
        ASSERT_EQ(read.size(), size_t(got * slice));
        ASSERT_EQ(held.size(), read.size());
        EXPECT_TRUE(std::equal(read.begin(), read.end(), held.begin()));
        if (got > 0) {
            EXPECT_EQ(read.data(), buffer.data());
            // The in-memory volume lends its own samples: no copy.
            EXPECT_GE(held.data(), memory->samples().data());
            EXPECT_LE(held.data() + held.size(), memory->samples().data() + 10 * slice);
            EXPECT_TRUE(unused.empty());
        }
    }
    memory->rewind();
    EXPECT_EQ(memory->readInPlace(3).data(), memory->samples().data());
    EXPECT_EQ(memory->readInPlace(20).size(), size_t(7 * slice));
    EXPECT_TRUE(memory->readInPlace(1).empty());
}

INSTANTIATE_TEST_SUITE_P(Formats, SlabInterface, ::testing::Values("v.nrrd", "v.nhdr", "v.mha"),
                         [](const auto& param) {
                             std::string name = param.param;
                             name[1] = '_';
                             return name;
                         });

long peakRssKiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss;  // KiB on Linux
}

// 256^3 uint8 is 16 MiB on disk and would be 64 MiB as floats: a reader that
// held the volume would grow the peak RSS by far more than the 8 MiB allowed.
TEST(SlabMemory, LargeRawVolumeIsReadThroughASmallBuffer) {
    TempDir dir;
    constexpr int64_t n = 256;
    double expectedSum = 0;
    {
        std::ofstream out(dir / "big.raw", std::ios::binary);
        std::string slice(size_t(n * n), '\0');
        for (int64_t k = 0; k < n; ++k) {
            for (int64_t j = 0; j < n; ++j)
                for (int64_t i = 0; i < n; ++i) {
                    const auto v = static_cast<unsigned char>((i * 3 + j * 5 + k * 7) & 0xff);
                    slice[size_t(j * n + i)] = static_cast<char>(v);
                    expectedSum += v;
                }
            out.write(slice.data(), static_cast<std::streamsize>(slice.size()));
        }
    }
    ASSERT_EQ(std::filesystem::file_size(dir / "big.raw"), uint64_t(n * n * n));
    VolumeOpenOptions o;
    o.raw = RawLayout{{n, n, n}, ScalarType::UInt8};
    auto source = openVolume(dir / "big.raw", o);
    std::vector<float> buffer(size_t(4 * n * n));  // exactly 4 slices
    const long before = peakRssKiB();
    double sum = 0;
    int64_t slices = 0;
    for (int64_t got; (got = source->read(4, buffer)) > 0; slices += got) {
        ASSERT_EQ(got, 4);
        for (float v : buffer) sum += v;
    }
    const long growthKiB = peakRssKiB() - before;
    EXPECT_EQ(slices, n);
    EXPECT_EQ(sum, expectedSum);
    EXPECT_LT(growthKiB, 8 * 1024) << "peak RSS grew by " << growthKiB << " KiB";
}

}  // namespace
}  // namespace mcvr
