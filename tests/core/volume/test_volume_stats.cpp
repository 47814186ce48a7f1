// scanVolume's statistics over all slices, and the refusal of a volume
// whose samples are all zero.

#include <gtest/gtest.h>

#include "core/volume/volume_stats.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

InMemoryVolume volume(std::array<int64_t, 3> dims, std::vector<float> samples) {
    VolumeInfo info;
    info.dims = dims;
    info.path = "mem/volume.nrrd";
    return InMemoryVolume(info, std::move(samples));
}

TEST(ScanVolume, MinMaxSumAndNonZeroCount) {
    // 300 x 300 x 30 voxels: slabs of 11 slices, so the scan spans several.
    const int64_t n = 300 * 300 * 30;
    std::vector<float> s(size_t(n), 0.0f);
    double sum = 0;
    int64_t nonZero = 0;
    for (int64_t i = 0; i < n; i += 7) {
        s[size_t(i)] = float(i % 1000) + 0.5f;
        sum += double(s[size_t(i)]);
        ++nonZero;
    }
    s[size_t(n - 1)] = 5000.0f;
    sum += 5000.0;
    ++nonZero;
    auto v = volume({300, 300, 30}, s);
    const VolumeStats stats = scanVolume(v);
    EXPECT_EQ(stats.min, 0.0f);
    EXPECT_EQ(stats.max, 5000.0f);
    EXPECT_DOUBLE_EQ(stats.sum, sum);
    EXPECT_EQ(stats.nonZero, nonZero);
    EXPECT_EQ(stats.count, n);
    EXPECT_DOUBLE_EQ(stats.mean(), sum / double(n));
    EXPECT_NO_THROW(requireNonZero(stats, v.info()));
    // It rewinds: the source reads from slice 0 afterwards.
    std::vector<float> slice(300 * 300);
    EXPECT_EQ(v.read(1, slice), 1);
    EXPECT_EQ(slice[7], s[7]);
}

TEST(ScanVolume, MinimumOfAVolumeWithoutZeros) {
    auto v = volume({2, 1, 2}, {4.0f, 3.0f, 9.0f, 2.5f});
    const VolumeStats stats = scanVolume(v);
    EXPECT_EQ(stats.min, 2.5f);
    EXPECT_EQ(stats.max, 9.0f);
    EXPECT_EQ(stats.nonZero, 4);
}

TEST(ScanVolume, AllZeroVolumeIsRefused) {
    auto v = volume({4, 4, 4}, std::vector<float>(64, 0.0f));
    const VolumeStats stats = scanVolume(v);
    EXPECT_EQ(stats.nonZero, 0);
    EXPECT_EQ(stats.max, 0.0f);
    test::expectVolumeError([&] { requireNonZero(stats, v.info()); },
                            {"mem/volume.nrrd: every sample is zero: there is nothing to sample"});
}

}  // namespace
}  // namespace mcvr
