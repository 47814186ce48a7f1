// Preprocessing: the clouds of every method and kernel follow the
// reconstructed density (chi-square over 3-D cells against the exact cell
// integrals), prefixes are unbiased samples, results are deterministic and
// independent of how the volume is cut into slabs, and QMC is far more even
// than random sampling.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "core/sampling/kernel.h"
#include "core/sampling/preprocess.h"
#include "core/util/error.h"
#include "tests/support/statistics.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

// Cells of `perVoxel` per voxel over the reconstruction's support.
struct CellGrid {
    glm::dvec3 lo;
    glm::ivec3 n;
    double width;

    CellGrid(const VolumeInfo& v, KernelType k, int perVoxel) : width(1.0 / perVoxel) {
        const double r = kernelRadius(k);
        lo = glm::dvec3(-r);
        for (int a = 0; a < 3; ++a)
            n[a] = int(std::lround((double(v.dims[a]) - 1 + 2 * r) * perVoxel));
    }
    int count() const { return n.x * n.y * n.z; }
    int index(const glm::dvec3& u) const {
        glm::ivec3 c;
        for (int a = 0; a < 3; ++a)
            c[a] = std::clamp(int(std::floor((u[a] - lo[a]) / width)), 0, n[a] - 1);
        return (c.z * n.y + c.y) * n.x + c.x;
    }
};

// Exact probability of each cell: sum over voxels of f times the product of
// the kernel's 1-D integrals over the cell's intervals.
std::vector<double> exactCellProbabilities(const InMemoryVolume& vol, KernelType k,
                                           const CellGrid& g) {
    const auto& d = vol.info().dims;
    std::vector<std::vector<double>> w(3);  // w[a][cell * n_a + i]
    for (int a = 0; a < 3; ++a) {
        w[a].resize(size_t(g.n[a] * d[a]));
        for (int c = 0; c < g.n[a]; ++c)
            for (int64_t i = 0; i < d[a]; ++i) {
                const double x0 = g.lo[a] + c * g.width, x1 = x0 + g.width;
                w[a][size_t(c * d[a] + i)] =
                    kernelCdf(k, x1 - double(i)) - kernelCdf(k, x0 - double(i));
            }
    }
    double total = 0.0;
    for (float f : vol.samples()) total += f;
    std::vector<double> p(size_t(g.count()), 0.0);
    for (int cz = 0; cz < g.n.z; ++cz)
        for (int cy = 0; cy < g.n.y; ++cy)
            for (int cx = 0; cx < g.n.x; ++cx) {
                double s = 0.0;
                for (int64_t kz = 0; kz < d[2]; ++kz) {
                    const double wz = w[2][size_t(cz * d[2] + kz)];
                    if (wz == 0.0) continue;
                    for (int64_t j = 0; j < d[1]; ++j) {
                        const double wy = w[1][size_t(cy * d[1] + j)];
                        if (wy == 0.0) continue;
                        for (int64_t i = 0; i < d[0]; ++i)
                            s += vol.at(i, j, kz) * wz * wy * w[0][size_t(cx * d[0] + i)];
                    }
                }
                p[size_t((cz * g.n.y + cy) * g.n.x + cx)] = s / total;
            }
    return p;
}

std::vector<glm::dvec3> decode(const PointCloud& cloud, uint64_t count) {
    std::vector<glm::dvec3> out(count);
    const PositionBlock b = cloud.positions();
    for (uint64_t k = 0; k < count; ++k) {
        if (b.encoding == PositionEncoding::Float32)
            out[k] = glm::dvec3(b.float32[3 * k], b.float32[3 * k + 1], b.float32[3 * k + 2]);
        else
            out[k] = cloud.header().frame.decode(
                glm::dvec3(b.unorm16[3 * k], b.unorm16[3 * k + 1], b.unorm16[3 * k + 2]));
    }
    return out;
}

test::ChiSquareResult cellTest(const InMemoryVolume& vol, const PointCloud& cloud, uint64_t prefix,
                               int perVoxel = 2) {
    const KernelType k = cloud.header().kernel;
    const CellGrid grid(vol.info(), k, perVoxel);
    const auto p = exactCellProbabilities(vol, k, grid);
    std::vector<double> observed(p.size(), 0.0), expected(p.size());
    for (const auto& u : decode(cloud, prefix)) observed[size_t(grid.index(u))] += 1.0;
    for (size_t c = 0; c < p.size(); ++c) expected[c] = p[c] * double(prefix);
    return test::chiSquare(observed, expected);
}

PointCloud draw(InMemoryVolume& vol, SamplingMethod m, KernelType k, uint64_t samples,
                uint64_t seed = kDefaultSeed, size_t slabBytes = size_t(64) << 20) {
    PreprocessOptions o;
    o.method = m;
    o.kernel = k;
    o.samples = samples;
    o.seed = seed;
    o.positions = PositionEncoding::Float32;
    o.slabBytes = slabBytes;
    o.chunkSamples = 4096;
    return preprocess(vol, o);
}

const KernelType kKernels[] = {KernelType::Box, KernelType::Tent, KernelType::BSpline};

TEST(Preprocess, MonteCarloFollowsTheDensity) {
    auto vol = test::makeLumpyVolume(5, 4, 6);
    const double alpha = test::sidak(0.01, 6);
    for (KernelType k : kKernels) {
        const PointCloud cloud = draw(*vol, SamplingMethod::MonteCarlo, k, 300000);
        const auto whole = cellTest(*vol, cloud, cloud.size());
        EXPECT_GT(whole.pValue, alpha) << kernelName(k) << ": " << whole.describe();
        // Every prefix is itself an unbiased sample.
        const auto prefix = cellTest(*vol, cloud, 20000);
        EXPECT_GT(prefix.pValue, alpha) << kernelName(k) << " prefix: " << prefix.describe();
    }
}

TEST(Preprocess, MonteCarloVoxelChoiceIsExact) {
    // With the box kernel a sample stays inside its voxel, so the counts per
    // voxel test the voxel choice of Eq. 14 alone.
    auto vol = test::makeLumpyVolume(7, 6, 5, 11);
    const PointCloud cloud = draw(*vol, SamplingMethod::MonteCarlo, KernelType::Box, 500000);
    const auto& d = vol->info().dims;
    std::vector<double> observed(size_t(vol->info().voxelCount()), 0.0), expected(observed.size());
    for (const auto& u : decode(cloud, cloud.size())) {
        const int64_t i = std::lround(u.x), j = std::lround(u.y), k = std::lround(u.z);
        observed[size_t((k * d[1] + j) * d[0] + i)] += 1.0;
    }
    double total = 0.0;
    for (float f : vol->samples()) total += f;
    for (size_t v = 0; v < expected.size(); ++v) {
        expected[v] = vol->samples()[v] / total * double(cloud.size());
        if (vol->samples()[v] == 0.0f) {
            EXPECT_EQ(observed[v], 0.0) << "sample in empty voxel " << v;
        }
    }
    const auto r = test::chiSquare(observed, expected);
    EXPECT_GT(r.pValue, 0.01) << r.describe();
}

// The cell test of a whole cloud of 2^17 requested samples, of which the
// samplers with a low-discrepancy stage keep 2^17 - 1.
test::ChiSquareResult cellTestOfLowDiscrepancy(InMemoryVolume& vol, SamplingMethod m,
                                               KernelType k) {
    const PointCloud cloud = draw(vol, m, k, 1 << 17);
    EXPECT_EQ(cloud.size(), (1u << 17) - 1);
    return cellTest(vol, cloud, cloud.size());
}

TEST(Preprocess, HybridFollowsTheDensity) {
    auto vol = test::makeLumpyVolume(5, 4, 6, 5);
    for (KernelType k : kKernels) {
        const auto r = cellTestOfLowDiscrepancy(*vol, SamplingMethod::Hybrid, k);
        EXPECT_GT(r.pValue, test::sidak(0.01, 3)) << kernelName(k) << ": " << r.describe();
    }
}

TEST(Preprocess, QuasiMonteCarloFollowsTheDensityMoreEvenlyThanRandom) {
    auto vol = test::makeLumpyVolume(5, 4, 6, 9);
    for (KernelType k : kKernels) {
        const auto r = cellTestOfLowDiscrepancy(*vol, SamplingMethod::QuasiMonteCarlo, k);
        // A random sample gives chi2 close to its dof; a low-discrepancy set
        // that follows the density exactly gives far less.
        EXPECT_LT(r.statistic, 0.25 * r.dof) << kernelName(k) << ": " << r.describe();
        const PointCloud mc = draw(*vol, SamplingMethod::MonteCarlo, k, (1u << 17) - 1);
        const auto rmc = cellTest(*vol, mc, mc.size());
        EXPECT_LT(r.statistic, 0.25 * rmc.statistic) << kernelName(k);
    }
}

// The largest difference between the empirical and exact CDF of one axis
// (Kolmogorov-Smirnov distance over a fine grid of that axis).
double marginalDistance(const InMemoryVolume& vol, const PointCloud& cloud, int axis) {
    const KernelType k = cloud.header().kernel;
    const auto& d = vol.info().dims;
    std::vector<double> mass(size_t(d[axis]), 0.0);
    double total = 0.0;
    for (int64_t z = 0; z < d[2]; ++z)
        for (int64_t y = 0; y < d[1]; ++y)
            for (int64_t x = 0; x < d[0]; ++x) {
                const int64_t idx[3] = {x, y, z};
                mass[size_t(idx[axis])] += vol.at(x, y, z);
                total += vol.at(x, y, z);
            }
    const double r = kernelRadius(k), lo = -r, hi = double(d[axis]) - 1 + r;
    const int bins = 4096;
    std::vector<double> hist(bins + 1, 0.0);
    for (const auto& u : decode(cloud, cloud.size()))
        hist[size_t(std::clamp(int((u[axis] - lo) / (hi - lo) * bins), 0, bins))] += 1.0;
    double cum = 0.0, worst = 0.0;
    for (int b = 0; b < bins; ++b) {
        cum += hist[size_t(b)];
        const double x = lo + (hi - lo) * (b + 1) / bins;
        double exact = 0.0;
        for (int64_t i = 0; i < d[axis]; ++i)
            exact += mass[size_t(i)] * kernelCdf(k, x - double(i));
        worst = std::max(worst, std::abs(cum / double(cloud.size()) - exact / total));
    }
    return worst;
}

TEST(Preprocess, QuasiMonteCarloMarginalsMatchTheDensity) {
    auto vol = test::makeLumpyVolume(6, 5, 7, 4);
    for (KernelType k : kKernels) {
        const PointCloud cloud = draw(*vol, SamplingMethod::QuasiMonteCarlo, k, 1 << 16);
        // A random sample's distance is about 0.87 / sqrt(M). The z marginal
        // is stratified exactly by H2 (about 1 / M); y and x follow through
        // the conditionals with the 2-D and 3-D Halton discrepancy, measured
        // at 0.09 and 0.22 / sqrt(M) for M = 2^16 (and falling as M^-0.75 and
        // M^-0.65).
        const double mcScale = 1.0 / std::sqrt(double(cloud.size()));
        EXPECT_LT(marginalDistance(*vol, cloud, 2), 0.01 * mcScale) << kernelName(k) << " z";
        EXPECT_LT(marginalDistance(*vol, cloud, 1), 0.15 * mcScale) << kernelName(k) << " y";
        EXPECT_LT(marginalDistance(*vol, cloud, 0), 0.35 * mcScale) << kernelName(k) << " x";
    }
}

TEST(Preprocess, DeterministicForASeedAndIndependentOfSlabs) {
    auto vol = test::makeLumpyVolume(6, 5, 9, 2);
    for (SamplingMethod m :
         {SamplingMethod::MonteCarlo, SamplingMethod::Hybrid, SamplingMethod::QuasiMonteCarlo}) {
        for (KernelType k : kKernels) {
            const PointCloud a = draw(*vol, m, k, 5000, 42);
            const PointCloud b = draw(*vol, m, k, 5000, 42, 1);  // one slice per slab
            ASSERT_EQ(a.size(), b.size());
            auto pa = decode(a, a.size()), pb = decode(b, b.size());
            EXPECT_TRUE(decode(draw(*vol, m, k, 5000, 42), a.size()) == pa)
                << "not deterministic: " << methodName(m) << " " << kernelName(k);
            if (m == SamplingMethod::MonteCarlo) {
                // Monte Carlo writes each chunk in the order its slabs are
                // visited, then shuffles it: the set in each chunk is the
                // same whatever the slabs, its order within the chunk not.
                const auto chunk = std::ptrdiff_t(a.header().chunkSamples);
                for (auto* p : {&pa, &pb})
                    for (std::ptrdiff_t c = 0; c < std::ptrdiff_t(p->size()); c += chunk)
                        std::sort(p->begin() + c,
                                  p->begin() + std::min(c + chunk, std::ptrdiff_t(p->size())),
                                  [](const glm::dvec3& x, const glm::dvec3& y) {
                                      return std::tie(x.x, x.y, x.z) < std::tie(y.x, y.y, y.z);
                                  });
            }
            EXPECT_TRUE(pa == pb) << methodName(m) << " " << kernelName(k);
            if (m != SamplingMethod::QuasiMonteCarlo) {
                const PointCloud c = draw(*vol, m, k, 5000, 43);
                EXPECT_FALSE(decode(c, c.size()) == pa) << "seed ignored by " << methodName(m);
            }
        }
    }
}

TEST(Preprocess, MassesOfAnEarlierScanGiveTheSameCloud) {
    auto vol = test::makeLumpyVolume(7, 6, 9, 3);
    for (SamplingMethod m :
         {SamplingMethod::MonteCarlo, SamplingMethod::Hybrid, SamplingMethod::QuasiMonteCarlo}) {
        PreprocessOptions o;
        o.method = m;
        o.samples = 4095;
        o.chunkSamples = 1024;
        const PointCloud plain = preprocess(*vol, o);
        vol->rewind();
        const SliceMasses masses = scanSliceMasses(*vol, o);
        const PointCloud reused = preprocess(*vol, o, masses);
        EXPECT_EQ(plain.header().contentHash(), reused.header().contentHash()) << methodName(m);
        EXPECT_TRUE(decode(plain, plain.size()) == decode(reused, reused.size())) << methodName(m);
    }
    SliceMasses wrong;
    wrong.slice.assign(3, 1.0);
    wrong.total = 3;
    EXPECT_THROW(preprocess(*vol, PreprocessOptions{}, wrong), ArgumentError);
}

TEST(Preprocess, CountsRoundToPowersOfTwoMinusOne) {
    EXPECT_EQ(roundedSampleCount(SamplingMethod::MonteCarlo, 1000), 1000u);
    EXPECT_EQ(roundedSampleCount(SamplingMethod::QuasiMonteCarlo, uint64_t(1) << 24),
              (1u << 24) - 1);
    EXPECT_EQ(roundedSampleCount(SamplingMethod::Hybrid, 1000000), (1u << 20) - 1);
    EXPECT_EQ(roundedSampleCount(SamplingMethod::QuasiMonteCarlo, 700000), (1u << 19) - 1);
}

TEST(Preprocess, RefusesAnAllZeroVolume) {
    auto vol = test::makeVolume(4, 4, 4, [](int64_t, int64_t, int64_t) { return 0.0f; });
    try {
        draw(*vol, SamplingMethod::MonteCarlo, KernelType::Tent, 100);
        FAIL() << "no error for an all-zero volume";
    } catch (const VolumeError& e) {
        EXPECT_NE(std::string(e.what()).find("every sample is zero"), std::string::npos)
            << e.what();
    }
}

TEST(Preprocess, ThinAndSingleVoxelVolumes) {
    // n x n x 1 and a single bright voxel: every method still places its
    // samples inside the support.
    auto thin = test::makeLumpyVolume(6, 5, 1, 3);
    auto dot = test::makeVolume(5, 5, 5, [](int64_t i, int64_t j, int64_t k) {
        return i == 2 && j == 2 && k == 2 ? 1000.0f : 0.0f;
    });
    for (SamplingMethod m :
         {SamplingMethod::MonteCarlo, SamplingMethod::Hybrid, SamplingMethod::QuasiMonteCarlo}) {
        for (KernelType k : kKernels) {
            const PointCloud a = draw(*thin, m, k, 4095);
            const auto ra = cellTest(*thin, a, a.size(), 1);
            EXPECT_GT(ra.pValue, 1e-4) << "thin " << methodName(m) << " " << kernelName(k);
            const PointCloud b = draw(*dot, m, k, 4095);
            const double r = kernelRadius(k);
            for (const auto& u : decode(b, b.size()))
                for (int ax = 0; ax < 3; ++ax) ASSERT_LE(std::abs(u[ax] - 2.0), r + 1e-9);
        }
    }
}

}  // namespace
}  // namespace mcvr
