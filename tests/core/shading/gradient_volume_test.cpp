// The gradient-magnitude volume yields |grad f| at every grid point, read in
// any slab sizes, and hashes the density it reads like hashVolume() does.

#include <gtest/gtest.h>

#include "core/shading/gradient_magnitude_volume.h"
#include "core/shading/slice_window.h"
#include "core/util/error.h"
#include "core/volume/volume_hash.h"
#include "tests/core/shading/shading_test_util.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

std::vector<float> readInSlabs(SlabSource& source, int64_t slices) {
    const VolumeInfo& info = source.info();
    std::vector<float> all, slab(size_t(slices * info.sliceVoxels()));
    while (int64_t got = source.read(slices, slab))
        all.insert(all.end(), slab.begin(), slab.begin() + got * info.sliceVoxels());
    return all;
}

TEST(GradientMagnitudeVolume, YieldsTheCentralDifferenceMagnitudeInAnySlabs) {
    auto density = test::makeLumpyVolume(7, 5, 9);
    const InMemoryVolume expected = test::gradientMagnitudes(*density);
    GradientMagnitudeVolume magnitude(*density);
    EXPECT_EQ(magnitude.info().dims, density->info().dims);
    for (int64_t slices : {1, 2, 4, 9, 20}) {
        magnitude.rewind();
        const std::vector<float> got = readInSlabs(magnitude, slices);
        ASSERT_EQ(got.size(), expected.samples().size()) << slices;
        for (size_t v = 0; v < got.size(); ++v)
            ASSERT_NEAR(got[v], expected.samples()[v], 1e-5 * (1.0 + expected.samples()[v]))
                << "slab " << slices << " voxel " << v;
    }
}

TEST(GradientMagnitudeVolume, HonoursAnisotropicSpacing) {
    auto density = test::makeVolume(
        6, 6, 6, [](int64_t i, int64_t j, int64_t k) { return float(i + 2 * j + 3 * k); },
        glm::dvec3(0.5, 2.0, 4.0));
    GradientMagnitudeVolume magnitude(*density);
    const std::vector<float> got = readInSlabs(magnitude, 6);
    // An interior point: gradient (1 / 0.5, 2 / 2, 3 / 4) per millimetre.
    const size_t v = size_t((3 * 6 + 3) * 6 + 3);
    EXPECT_NEAR(got[v], std::sqrt(4.0 + 1.0 + 0.5625), 1e-5);
}

TEST(GradientMagnitudeVolume, HashesTheDensityOnAFullPass) {
    auto density = test::makeLumpyVolume(6, 4, 5);
    const std::string expected = hashVolume(*density);
    GradientMagnitudeVolume magnitude(*density);
    EXPECT_EQ(magnitude.densityHash(), "");
    std::vector<float> slab(size_t(2 * 6 * 4));
    magnitude.read(2, slab);
    EXPECT_EQ(magnitude.densityHash(), "");
    readInSlabs(magnitude, 2);
    EXPECT_EQ(magnitude.densityHash(), expected);
    magnitude.rewind();
    readInSlabs(magnitude, 3);
    EXPECT_EQ(magnitude.densityHash(), expected);
}

TEST(GradientMagnitudeVolume, RefusesATooSmallOutput) {
    auto density = test::makeLumpyVolume(6, 4, 5);
    GradientMagnitudeVolume magnitude(*density);
    std::vector<float> slab(10);
    EXPECT_THROW(magnitude.read(1, slab), ArgumentError);
}

TEST(SliceWindow, HoldsTheCoveredSlicesAndReadsEachOnce) {
    auto density = test::makeLumpyVolume(3, 2, 10);
    SliceWindow window(*density);
    int64_t seen = 0;
    window.onRead = [&](std::span<const float> s) { seen += int64_t(s.size()) / 6; };
    window.cover(-1, 2);
    EXPECT_EQ(window.slice(-1), nullptr);
    EXPECT_EQ(window.slice(1)[0], density->at(0, 0, 1));
    window.cover(5, 8);  // skips slices 2 .. 4 but still reads them
    EXPECT_EQ(window.slice(7)[5], density->at(2, 1, 7));
    EXPECT_EQ(window.slice(10), nullptr);
    window.cover(8, 12);
    EXPECT_EQ(seen, 10);
    EXPECT_EQ(window.slicesRead(), 10);
    window.rewind();
    window.cover(0, 1);
    EXPECT_EQ(window.slice(0)[0], density->at(0, 0, 0));
}

}  // namespace
}  // namespace mcvr
