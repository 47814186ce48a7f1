// The content hash: independent of how samples are split into updates and of
// the file format, sensitive to every sample bit, the length, dimensions and
// spacing, and fast enough to key the server's cache.

#include <algorithm>
#include <chrono>
#include <random>

#include <gtest/gtest.h>

#include "core/volume/volume_hash.h"
#include "core/volume_io/open_volume.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

std::vector<float> randomSamples(size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 100.0f);
    std::vector<float> v(n);
    for (float& x : v) x = u(rng);
    return v;
}

std::string hashOf(std::span<const float> v) {
    VolumeHasher h;
    h.update(v);
    return h.hex();
}

TEST(VolumeHasher, DigestIs32LowerCaseHexDigits) {
    const std::string hex = hashOf(randomSamples(10, 1));
    ASSERT_EQ(hex.size(), 32u);
    for (char c : hex) EXPECT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')) << hex;
    EXPECT_NE(hashOf({}), hashOf(randomSamples(1, 1)));
}

TEST(VolumeHasher, SplittingTheSamplesDoesNotChangeTheDigest) {
    const auto v = randomSamples(1001, 2);
    const std::string whole = hashOf(v);
    for (size_t piece : {1, 2, 3, 5, 7, 8, 9, 15, 17, 500}) {
        VolumeHasher h;
        for (size_t i = 0; i < v.size(); i += piece)
            h.update(std::span<const float>(v).subspan(i, std::min(piece, v.size() - i)));
        EXPECT_EQ(h.hex(), whole) << piece;
    }
}

TEST(VolumeHasher, EveryChangeChangesTheDigest) {
    const auto v = randomSamples(257, 3);
    const std::string base = hashOf(v);
    for (size_t i : {size_t(0), size_t(128), size_t(256)}) {
        for (int bit : {0, 17, 31}) {
            auto w = v;
            uint32_t b = std::bit_cast<uint32_t>(w[i]) ^ (1u << bit);
            w[i] = std::bit_cast<float>(b);
            EXPECT_NE(hashOf(w), base) << i << " " << bit;
        }
    }
    auto swapped = v;
    std::swap(swapped[10], swapped[11]);
    EXPECT_NE(hashOf(swapped), base);
    // Whole words swapped, between lanes and within one lane.
    for (size_t far : {size_t(2), size_t(8)}) {
        auto words = v;
        std::swap_ranges(words.begin() + 40, words.begin() + 42, words.begin() + 40 + long(far));
        EXPECT_NE(hashOf(words), base) << far;
    }
    auto longer = v;
    longer.push_back(0.0f);
    EXPECT_NE(hashOf(longer), base);
    EXPECT_NE(hashOf(std::vector<float>(256, 0.0f)), hashOf(std::vector<float>(257, 0.0f)));
    VolumeHasher withWord;
    withWord.updateWord(1);
    withWord.update(v);
    EXPECT_NE(withWord.hex(), base);
}

TEST(HashVolume, SameSamplesSameHashWhateverTheFile) {
    test::TempDir dir;
    const auto values = test::patternValues(6, 5, 4);
    test::writeFile(dir / "a.nrrd",
                    "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 6 5 4\n"
                    "spacings: 1 1 2\nencoding: gzip\n\n" +
                        test::gzipBytes(test::encodeSamples(values, ScalarType::UInt8)));
    test::writeFile(dir / "b.raw", test::encodeSamples(values, ScalarType::Float32, true));
    VolumeOpenOptions o;
    o.raw = RawLayout{{6, 5, 4}, ScalarType::Float32, glm::dvec3(1, 1, 2), true};
    auto a = openVolume(dir / "a.nrrd");
    auto b = openVolume(dir / "b.raw", o);
    const std::string ha = hashVolume(*a);
    EXPECT_EQ(ha, hashVolume(*b));
    EXPECT_EQ(ha, hashVolume(*a));  // it rewinds before and after
    EXPECT_EQ(test::readSamples(*a, 4), test::asFloats(values));

    o.raw->spacing = glm::dvec3(1, 1, 1);
    EXPECT_NE(hashVolume(*openVolume(dir / "b.raw", o)), ha);
    o.raw->spacing = glm::dvec3(1, 1, 2);
    o.raw->dims = {5, 6, 4};
    EXPECT_NE(hashVolume(*openVolume(dir / "b.raw", o)), ha);
}

#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
// The target is 1 GB/s; half of it is required, best of three runs, so that
// a loaded machine does not fail the test while a slow hash still does.
TEST(VolumeHasher, HashesAtLeastHalfAGigabytePerSecond) {
    const std::vector<float> v = randomSamples(size_t(8) << 20, 4);  // 32 MiB
    double best = 0;
    for (int run = 0; run < 3; ++run) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::string hex = hashOf(v);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ASSERT_EQ(hex.size(), 32u);
        best = std::max(best, double(v.size() * sizeof(float)) / s);
    }
    EXPECT_GT(best, 0.5e9) << "hash throughput " << best / 1e9 << " GB/s";
}
#endif

}  // namespace
}  // namespace mcvr
