// The samplers' fast paths against straightforward definitions, bit for
// bit: quasi-Monte Carlo (batched, sorted by y piece, searches started from
// quantile guides, stored in sorted order and bit-reversed) against one
// sample at a time; hybrid (stored in sorted order, then bit-reversed)
// against a store at the generation index; and Monte Carlo, chunk by
// chunk, against each sample's voxel found by bisection of the whole
// volume's CDF at r_k, plus its kernel offset. The vector loops (AVX-512)
// of both against their scalar ones.

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include "core/sampling/conditional_x8.h"
#include "core/sampling/counter_rng.h"
#include "core/sampling/kernel_offset.h"
#include "core/sampling/monte_carlo_x8.h"
#include "core/sampling/preprocess.h"
#include "core/sampling/sampler_passes.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

const KernelType kKernels[] = {KernelType::Box, KernelType::Tent, KernelType::BSpline};

PreprocessOptions options(SamplingMethod m, KernelType k, uint64_t samples, PositionEncoding e,
                          size_t slabBytes) {
    PreprocessOptions o;
    o.method = m;
    o.kernel = k;
    o.samples = samples;
    o.positions = e;
    o.slabBytes = slabBytes;
    o.chunkSamples = 1000;
    return o;
}

bool samePositions(const PointCloud& a, const PointCloud& b) {
    return std::ranges::equal(a.unorm16(), b.unorm16()) &&
           std::ranges::equal(a.float32(), b.float32());
}

// Volumes on which the special cases happen: empty slices and voxels; three
// equal slices whose rows hold 1, 0 and 2 (the sample k = 1 has z on the
// boundary of the middle slice and y, at H3 = 1/3, on the empty row, so the
// sampler moves y off it); slices 0 and 2 equal and 1 empty (the sample
// with z at the middle moves z off the empty slice).
std::vector<std::unique_ptr<InMemoryVolume>> volumes() {
    std::vector<std::unique_ptr<InMemoryVolume>> v;
    v.push_back(test::makeLumpyVolume(9, 7, 11, 3));
    v.push_back(test::makeVolume(1, 3, 3, [](int64_t, int64_t j, int64_t) {
        return j == 0 ? 1.0f : (j == 2 ? 2.0f : 0.0f);
    }));
    v.push_back(test::makeVolume(5, 4, 3, [](int64_t i, int64_t j, int64_t k) {
        return k == 1 ? 0.0f : float(1 + (i * 7 + j * 3) % 5);
    }));
    return v;
}

template <class Reference>
void expectSameAsReference(SamplingMethod method, uint64_t samples, Reference&& reference,
                           bool vectorLoops = true) {
    for (auto& vol : volumes())
        for (KernelType k : kKernels)
            for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32})
                for (size_t slabBytes : {size_t(64) << 20, size_t(1)}) {
                    PreprocessOptions o = options(method, k, samples, e, slabBytes);
                    o.vectorLoops = vectorLoops;
                    const PointCloud fast = preprocess(*vol, o);
                    PointCloud ref(fast.header());
                    const SliceMasses masses = scanSliceMasses(*vol, o);
                    vol->rewind();
                    reference(*vol, masses, o, ref);
                    EXPECT_TRUE(samePositions(fast, ref))
                        << methodName(method) << " " << kernelName(k) << " " << encodingName(e)
                        << " slab " << slabBytes << " on " << vol->info().dims[0] << "x"
                        << vol->info().dims[1] << "x" << vol->info().dims[2];
                }
}

TEST(SamplerPaths, QuasiMonteCarloEqualsSampleBySample) {
    expectSameAsReference(SamplingMethod::QuasiMonteCarlo, 1 << 15, sampleConditionalDirect);
}

TEST(SamplerPaths, QuasiMonteCarloScalarSweepsEqualSampleBySample) {
    expectSameAsReference(SamplingMethod::QuasiMonteCarlo, 1 << 15, sampleConditionalDirect, false);
}

/// `volume` through read() alone, as a file is read: no slices in place.
class CopyingSource final : public SlabSource {
  public:
    explicit CopyingSource(InMemoryVolume& volume) : volume_(volume) {}
    const VolumeInfo& info() const override { return volume_.info(); }
    int64_t read(int64_t slices, std::span<float> out) override {
        return volume_.read(slices, out);
    }
    void rewind() override { volume_.rewind(); }

  private:
    InMemoryVolume& volume_;
};

// A quasi-Monte Carlo window one slice deep over a file whose first 30
// slices are empty: its reads of a few slices at a time pass over slices
// no piece samples, and the cloud is the in-memory one's.
TEST(SamplerPaths, QuasiMonteCarloPassesOverEmptySlicesReadFromAFile) {
    auto volume = test::makeVolume(6, 5, 40, [](int64_t i, int64_t j, int64_t k) {
        return k < 30 ? 0.0f : float(1 + (i + 2 * j + k) % 4);
    });
    for (KernelType k : kKernels) {
        const PreprocessOptions o =
            options(SamplingMethod::QuasiMonteCarlo, k, 4095, PositionEncoding::UNorm16, 1);
        const PointCloud inMemory = preprocess(*volume, o);
        CopyingSource file(*volume);
        EXPECT_TRUE(samePositions(preprocess(file, o), inMemory)) << kernelName(k);
    }
}

TEST(SamplerPaths, HybridEqualsDirectStores) {
    expectSameAsReference(SamplingMethod::Hybrid, 1 << 15, sampleHybridDirect);
}

// Sample k of a Monte Carlo cloud, by definition: the first non-zero voxel
// whose cumulative mass exceeds r_k times the total (the last one if
// rounding puts r_k past the end), plus its kernel offset.
template <KernelType K>
std::vector<glm::dvec3> monteCarloDefinition(const InMemoryVolume& vol, uint64_t samples,
                                             uint64_t seed) {
    const auto& d = vol.info().dims;
    std::vector<double> cum;
    std::vector<int64_t> voxel;
    double run = 0.0;
    for (size_t v = 0; v < vol.samples().size(); ++v)
        if (vol.samples()[v] > 0.0f) {
            cum.push_back(run += vol.samples()[v]);
            voxel.push_back(int64_t(v));
        }
    const CounterRng rng(seed);
    std::vector<glm::dvec3> out;
    for (uint64_t k = 0; k < samples; ++k) {
        const double t = rng.uniform(k, 0) * run;
        const size_t e = std::min<size_t>(
            size_t(std::upper_bound(cum.begin(), cum.end(), t) - cum.begin()), cum.size() - 1);
        const int64_t v = voxel[e];
        const glm::dvec3 centre(double(v % d[0]), double(v / d[0] % d[1]),
                                double(v / (d[0] * d[1])));
        out.push_back(centre + drawKernelOffset<K>(rng, k));
    }
    return out;
}

template <KernelType K>
void expectMonteCarloChunksHoldTheirSamples(InMemoryVolume& vol) {
    const PreprocessOptions o =
        options(SamplingMethod::MonteCarlo, K, 30000, PositionEncoding::Float32, size_t(64) << 20);
    const PointCloud cloud = preprocess(vol, o);
    PointCloud expected(cloud.header());
    const auto positions = monteCarloDefinition<K>(vol, cloud.size(), o.seed);
    for (uint64_t k = 0; k < cloud.size(); ++k) expected.set(k, positions[k]);
    using Point = std::tuple<float, float, float>;
    const auto chunk = [](const PointCloud& c, uint64_t first, uint64_t n) {
        std::vector<Point> p;
        for (uint64_t k = first; k < first + n; ++k)
            p.emplace_back(c.float32()[3 * k], c.float32()[3 * k + 1], c.float32()[3 * k + 2]);
        std::sort(p.begin(), p.end());
        return p;
    };
    bool reordered = false;
    for (uint64_t first = 0; first < cloud.size(); first += o.chunkSamples) {
        const uint64_t n = std::min<uint64_t>(o.chunkSamples, cloud.size() - first);
        ASSERT_TRUE(chunk(cloud, first, n) == chunk(expected, first, n))
            << kernelName(K) << ": chunk at " << first << " holds other samples";
        reordered |= !std::equal(cloud.float32().begin() + std::ptrdiff_t(3 * first),
                                 cloud.float32().begin() + std::ptrdiff_t(3 * (first + n)),
                                 expected.float32().begin() + std::ptrdiff_t(3 * first));
    }
    EXPECT_TRUE(reordered) << "chunks are not shuffled";
}

TEST(SamplerPaths, MonteCarloChunksHoldExactlyTheirSamples) {
    auto lumpy = test::makeLumpyVolume(23, 17, 9, 8);
    expectMonteCarloChunksHoldTheirSamples<KernelType::Box>(*lumpy);
    expectMonteCarloChunksHoldTheirSamples<KernelType::Tent>(*lumpy);
    expectMonteCarloChunksHoldTheirSamples<KernelType::BSpline>(*lumpy);
    // Twenty times as many voxels as samples: the search starts from a guide
    // of every fourth cell.
    auto wide = test::makeLumpyVolume(128, 96, 64, 9);
    expectMonteCarloChunksHoldTheirSamples<KernelType::Tent>(*wide);
}

// Where the vector search has most to do: long runs of faint voxels, which
// the guide table leaves many entries apart, between bright ones; and
// masses that are not integers, whose sums round.
std::unique_ptr<InMemoryVolume> faintAndBrightVolume() {
    return test::makeVolume(37, 29, 21, [](int64_t i, int64_t j, int64_t k) {
        const int64_t h = (i * 7 + j * 13 + k * 29) % 97;
        if (h < 30) return 0.0f;
        return h % 11 == 0 ? 250.5f : 0.03125f * float(1 + h % 5);
    });
}

// The cloud of `o` with the vector loops on and off, bit for bit.
void expectVectorGivesScalarBits(InMemoryVolume& vol, PreprocessOptions o) {
    const PointCloud vector = preprocess(vol, o);
    o.vectorLoops = false;
    const PointCloud scalar = preprocess(vol, o);
    EXPECT_TRUE(samePositions(vector, scalar))
        << methodName(o.method) << " " << kernelName(o.kernel) << " " << encodingName(o.positions)
        << " slab " << o.slabBytes << " on " << vol.info().dims[0] << "x" << vol.info().dims[1]
        << "x" << vol.info().dims[2];
}

TEST(SamplerPaths, MonteCarloVectorLoopsGiveTheScalarBits) {
    if (!hasMonteCarloX8()) GTEST_SKIP() << "this processor has no AVX-512 DQ: no vector loops";
    auto vols = volumes();
    vols.push_back(test::makeLumpyVolume(23, 17, 9, 8));
    vols.push_back(faintAndBrightVolume());
    // One slab; three (the vector bucket loop compares with every slab
    // boundary); one slice each, more slabs than it takes (the scalar one).
    for (auto& vol : vols)
        for (size_t slabBytes :
             {size_t(64) << 20,
              size_t(vol->info().sliceVoxels() * 16 * ((vol->info().dims[2] + 2) / 3)), size_t(1)})
            for (KernelType k : kKernels)
                for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32}) {
                    expectVectorGivesScalarBits(
                        *vol, options(SamplingMethod::MonteCarlo, k, 30001, e, slabBytes));
                }
}

// Rows long enough that the vector sweeps' scans take several steps: a
// faint stretch between bright voxels in every row.
std::unique_ptr<InMemoryVolume> longRowsVolume() {
    return test::makeVolume(211, 6, 5, [](int64_t i, int64_t j, int64_t k) {
        if ((i + j + k) % 53 == 0) return 40.0f + float(j);
        return i % 7 == 3 ? 0.0f : 0.01f * float(1 + (i * 3 + k) % 4);
    });
}

TEST(SamplerPaths, QuasiMonteCarloVectorSweepsGiveTheScalarBits) {
    if (!hasConditionalX8()) GTEST_SKIP() << "this processor has no AVX-512 DQ: no vector sweeps";
    auto vols = volumes();
    vols.push_back(test::makeLumpyVolume(23, 17, 9, 8));
    vols.push_back(faintAndBrightVolume());
    vols.push_back(longRowsVolume());
    for (auto& vol : vols)
        for (size_t slabBytes : {size_t(64) << 20, size_t(1)})
            for (KernelType k : kKernels)
                for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32}) {
                    expectVectorGivesScalarBits(*vol, options(SamplingMethod::QuasiMonteCarlo, k,
                                                              (1 << 15) - 1, e, slabBytes));
                }
}

}  // namespace
}  // namespace mcvr
