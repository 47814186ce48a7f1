// The vector loops that make a slab's CDF entries (cdf_entries_x8.h): the
// bits of the sequential sums wherever they are used, and the clouds of a
// volume whose slabs take both paths equal to those of the scalar loops.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/sampling/cdf_entries_x8.h"
#include "core/sampling/monte_carlo_x8.h"
#include "core/sampling/preprocess.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

struct Entries {
    std::vector<double> cum;
    std::vector<uint32_t> voxel;
};

// The definition: one addition after another, in voxel order.
Entries sequential(const std::vector<float>& p, double start, uint32_t first) {
    Entries out;
    double run = start;
    for (size_t v = 0; v < p.size(); ++v)
        if (p[v] > 0.0f) {
            out.cum.push_back(run += p[v]);
            out.voxel.push_back(first + uint32_t(v));
        }
    return out;
}

Entries vectorised(const std::vector<float>& p, double start, uint32_t first) {
    Entries out;
    out.cum.assign(p.size() + 1, -1.0);
    out.voxel.assign(p.size() + 1, 0xdeadbeef);
    const uint64_t n =
        cdfEntriesX8(p.data(), int64_t(p.size()), start, first, out.cum.data(), out.voxel.data());
    EXPECT_EQ(out.cum[n], -1.0) << "wrote past its entries";
    out.cum.resize(n);
    out.voxel.resize(n);
    return out;
}

// Whole numbers from 0 to 65535 with long empty and long full stretches.
std::vector<float> wholeSamples(size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<float> p(n);
    for (size_t v = 0; v < n; ++v) {
        const uint32_t r = rng();
        const bool empty = (v / 37) % 3 == 0;
        p[v] = empty ? 0.0f : float((r % 7 == 0) ? 65535u : r % 300);
    }
    return p;
}

TEST(CdfEntries, WholeSamplesGiveTheSequentialSumsBits) {
    if (!hasMonteCarloX8()) GTEST_SKIP() << "this processor has no AVX-512 DQ: no vector loops";
    for (size_t n : {0, 1, 7, 15, 16, 17, 31, 33, 1000, 4099})
        for (double start : {0.0, 12345.0, std::ldexp(1.0, 51) - 1e6}) {
            const std::vector<float> p = wholeSamples(n, uint32_t(n));
            const Entries want = sequential(p, start, 1000), got = vectorised(p, start, 1000);
            EXPECT_EQ(got.cum, want.cum) << n << " from " << start;
            EXPECT_EQ(got.voxel, want.voxel) << n << " from " << start;
        }
}

TEST(CdfEntries, SumsAreExactOnlyForWholeNumbersBelow2To52) {
    EXPECT_TRUE(cdfSumsExact(true, 0.0, 1e6));
    EXPECT_TRUE(cdfSumsExact(true, 4096.0, std::ldexp(1.0, 52) - 1.0));
    EXPECT_FALSE(cdfSumsExact(false, 0.0, 1e6));
    EXPECT_FALSE(cdfSumsExact(true, 0.5, 1e6));
    EXPECT_FALSE(cdfSumsExact(true, 0.0, std::ldexp(1.0, 52)));
    if (!hasMonteCarloX8()) return;
    // Why the bound: past 2^53 odd addends round, and the vector order of
    // the sums gives other bits than the sequential one.
    const std::vector<float> odd(40, 3.0f);
    EXPECT_NE(vectorised(odd, std::ldexp(1.0, 53), 0).cum,
              sequential(odd, std::ldexp(1.0, 53), 0).cum);
}

TEST(CdfEntries, SliceFillCountsAndFindsFractions) {
    if (!hasMonteCarloX8()) GTEST_SKIP() << "this processor has no AVX-512 DQ: no vector loops";
    std::vector<float> p = wholeSamples(1001, 3);
    size_t positive = 0;
    for (float f : p) positive += f > 0.0f;
    SliceFill fill = sliceFillX8(p.data(), int64_t(p.size()));
    EXPECT_EQ(fill.positive, positive);
    EXPECT_TRUE(fill.whole);
    for (float fraction : {0.5f, 1.25f, 1e-30f, 65535.5f, 4194303.5f}) {
        std::vector<float> q = p;
        q.back() = fraction;  // in the tail past the last whole vector
        const bool isWhole = std::trunc(fraction) == fraction;
        EXPECT_EQ(sliceFillX8(q.data(), int64_t(q.size())).whole, isWhole) << fraction;
        q = p;
        q[17] = fraction;
        EXPECT_EQ(sliceFillX8(q.data(), int64_t(q.size())).whole, isWhole) << fraction;
    }
    // What lies past n is not looked at.
    p[1000] = 0.5f;
    fill = sliceFillX8(p.data(), 1000);
    EXPECT_TRUE(fill.whole);
}

// The vector build where its sums are exact, the scalar one where they
// are not (fractions in the first slices make every later base a
// fraction too; a total above 2^52), against the scalar loops alone.
TEST(CdfEntries, CloudsOfEitherPathEqualTheScalarLoops) {
    if (!hasMonteCarloX8()) GTEST_SKIP() << "this processor has no AVX-512 DQ: no vector loops";
    const auto whole = test::makeVolume(33, 9, 12, [](int64_t i, int64_t j, int64_t k) {
        return float(((i * 5 + j * 3 + k) % 4 == 0) ? 0 : (i * 7 + j * 11 + k * 13) % 300);
    });
    const auto fractionsFirst = test::makeVolume(33, 9, 12, [](int64_t i, int64_t j, int64_t k) {
        const float v = float((i * 7 + j * 11 + k * 13) % 300);
        return k < 2 ? v * 0.37f : v;
    });
    // Past 2^53 an odd addend rounds, and the order of the sums shows.
    const auto huge = test::makeVolume(33, 9, 12, [](int64_t i, int64_t j, int64_t k) {
        if (i == 0 && j == 0 && k == 0) return 1.0e16f;
        return (i + j) % 3 == 0 ? 0.0f : float(1 + 2 * ((i * 7 + j * 5 + k) % 50));
    });
    for (const auto* vol : {whole.get(), fractionsFirst.get(), huge.get()})
        for (SamplingMethod m : {SamplingMethod::MonteCarlo, SamplingMethod::Hybrid})
            for (size_t slabBytes : {size_t(64) << 20, size_t(33 * 9 * 16 * 3)}) {
                PreprocessOptions o;
                o.method = m;
                o.samples = 20001;
                o.slabBytes = slabBytes;
                o.chunkSamples = 1000;
                auto& source = const_cast<InMemoryVolume&>(*vol);
                const PointCloud vector = preprocess(source, o);
                o.vectorLoops = false;
                const PointCloud scalar = preprocess(source, o);
                EXPECT_TRUE(std::ranges::equal(vector.unorm16(), scalar.unorm16()))
                    << methodName(m) << " slab " << slabBytes << " total "
                    << vector.header().totalMass;
            }
}

}  // namespace
}  // namespace mcvr
