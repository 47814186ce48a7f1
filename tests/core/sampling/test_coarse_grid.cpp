// The coarse grid of residual clouds: knot counts, fits, the prediction g at
// the fine voxels, and the residual masses that add back up to the density.

#include <gtest/gtest.h>

#include <cmath>

#include "core/sampling/coarse_grid.h"
#include "core/sampling/residual_source.h"
#include "core/util/error.h"
#include "core/volume/volume_hash.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

TEST(CoarseGrid, KnotsReachTheLastVoxel) {
    EXPECT_EQ(coarseKnots(1, 2), 1);
    EXPECT_EQ(coarseKnots(2, 2), 2);
    EXPECT_EQ(coarseKnots(5, 4), 2);
    EXPECT_EQ(coarseKnots(6, 4), 3);
    EXPECT_EQ(coarseKnots(256, 8), 33);
    for (int k : {2, 4, 8})
        for (int64_t n = 1; n < 40; ++n) EXPECT_GE((coarseKnots(n, k) - 1) * k, n - 1);
    EXPECT_THROW(CoarseGrid::zero({4, 4, 4}, 3), ArgumentError);
}

// g at fine voxel i is the trilinear interpolant of the knots, computed here
// in double from the definition.
double trilinear(const CoarseGrid& g, int64_t i, int64_t j, int64_t k) {
    double sum = 0.0;
    const int64_t at[3] = {i, j, k};
    int64_t lo[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(at[a] / g.factor, g.dims[size_t(a)] - 1);
        t[a] = double(at[a] - lo[a] * g.factor) / g.factor;
    }
    for (int c = 0; c < 8; ++c) {
        double w = 1.0;
        int64_t q[3];
        for (int a = 0; a < 3; ++a) {
            const int bit = (c >> a) & 1;
            w *= bit ? t[a] : 1.0 - t[a];
            q[a] = std::min(lo[a] + bit, g.dims[size_t(a)] - 1);
        }
        if (w > 0.0) sum += w * g.at(q[0], q[1], q[2]);
    }
    return sum;
}

TEST(CoarseGrid, PredictionIsTheTrilinearInterpolantOfTheKnots) {
    const auto volume = test::makeLumpyVolume(13, 9, 11);
    for (CoarseFit fit : {CoarseFit::TentMean, CoarseFit::BlockMean})
        for (int k : {2, 4, 8}) {
            const CoarseGrid grid = fitCoarseGrid(*volume, k, fit);
            std::vector<float> slice(13 * 9);
            for (int64_t z = 0; z < 11; ++z) {
                predictSlice(grid, z, slice);
                for (int64_t y = 0; y < 9; ++y)
                    for (int64_t x = 0; x < 13; ++x)
                        ASSERT_NEAR(slice[size_t(y * 13 + x)], trilinear(grid, x, y, z), 1e-3)
                            << coarseFitName(fit) << " K=" << k << " at " << x << "," << y << ","
                            << z;
            }
        }
}

TEST(CoarseGrid, FitsTheKnotsAndHashesTheVolumeInOnePass) {
    const auto volume = test::makeLumpyVolume(12, 7, 10);
    for (CoarseFit fit : {CoarseFit::TentMean, CoarseFit::BlockMean}) {
        std::string hash;
        const CoarseGrid grid = fitCoarseGrid(*volume, 4, fit, &hash);
        EXPECT_EQ(grid.dims, (std::array<int64_t, 3>{4, 3, 4}));
        EXPECT_EQ(hash, hashVolume(*volume));
        EXPECT_EQ(fitCoarseGrid(*volume, 4, fit).values, grid.values);
    }
    // Knot (1, 1, 1) sits at fine (4, 4, 4): its block is [2, 6) on each axis.
    const CoarseGrid block = fitCoarseGrid(*volume, 4, CoarseFit::BlockMean);
    double sum = 0.0;
    for (int64_t k = 2; k < 6; ++k)
        for (int64_t j = 2; j < 6; ++j)
            for (int64_t i = 2; i < 6; ++i) sum += volume->at(i, j, k);
    EXPECT_NEAR(block.at(1, 1, 1), sum / 64, 1e-4);
}

TEST(CoarseGrid, TentMeanOfAConstantIsThatConstant) {
    const auto volume = test::makeVolume(9, 6, 7, [](int64_t, int64_t, int64_t) { return 3.0f; });
    for (int k : {2, 4, 8}) {
        const CoarseGrid grid = fitCoarseGrid(*volume, k, CoarseFit::TentMean);
        for (const float v : grid.values) EXPECT_FLOAT_EQ(v, 3.0f);
        const ResidualMasses m = measureResiduals(*volume, grid);
        EXPECT_EQ(m.residual(), 0.0);
        EXPECT_EQ(m.density, 9.0 * 6 * 7 * 3);
    }
}

TEST(CoarseGrid, ResidualPartsAddBackUpToTheDensity) {
    const auto volume = test::makeLumpyVolume(10, 11, 9, 7);
    const CoarseGrid grid = fitCoarseGrid(*volume, 2, CoarseFit::TentMean);
    const ResidualMasses m = measureResiduals(*volume, grid);
    double predicted = 0.0;
    for (int64_t z = 0; z < 9; ++z)
        for (int64_t y = 0; y < 11; ++y)
            for (int64_t x = 0; x < 10; ++x) predicted += trilinear(grid, x, y, z);
    EXPECT_GT(m.positive, 0.0);
    EXPECT_GT(m.negative, 0.0);
    EXPECT_NEAR(m.density, predicted + m.positive - m.negative, 1e-6 * m.density);

    for (int sign : {+1, -1}) {
        ResidualSource part(*volume, grid, sign);
        const auto all = readAll(part);
        double sum = 0.0;
        for (const float v : all->samples()) {
            EXPECT_GE(v, 0.0f);
            sum += v;
        }
        EXPECT_NEAR(sum, sign > 0 ? m.positive : m.negative, 1e-9 * m.density);
    }
}

TEST(CoarseGrid, ARefittedVolumeIsRefused) {
    const auto volume = test::makeLumpyVolume(6, 6, 6);
    const auto other = test::makeLumpyVolume(6, 6, 5);
    const CoarseGrid grid = fitCoarseGrid(*volume, 2, CoarseFit::TentMean);
    EXPECT_THROW(ResidualSource(*other, grid, 1), ArgumentError);
}

}  // namespace
}  // namespace mcvr
