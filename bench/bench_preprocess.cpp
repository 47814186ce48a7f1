// Preprocessing speed: in-memory Monte Carlo, hybrid and quasi-Monte Carlo
// sampling of the engine CT (data/engine.nhdr in the source tree; a
// synthetic volume of the same size when it is absent), 1M and 16M samples,
// tent kernel, the volume in one slab as `mcvr-server bench` holds it.
// mc_scalar and qmc_scalar are mc and qmc without the AVX-512 loops, which
// give the same cloud. BM_FirstPass, BM_SliceTables and BM_BitReversal time
// three parts of preprocessing alone.
// Real time is the figure to compare with the targets; the process CPU time
// beside it is the steadier one on a shared machine. items/s = samples/s.
//
//   bench_preprocess --benchmark_min_time=1 --benchmark_repetitions=5

#include <malloc.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/sampling/bit_reversal.h"
#include "core/sampling/conditional_x8.h"
#include "core/sampling/kernel_inversion.h"
#include "core/sampling/preprocess.h"
#include "core/sampling/slice_table_window.h"
#include "core/util/error.h"
#include "core/util/huge_pages.h"
#include "core/util/uninitialized.h"
#include "core/volume/volume_hash.h"
#include "core/volume_io/open_volume.h"

namespace mcvr {
namespace {

// A smooth blob with an empty margin, 256 x 256 x 128 like the engine.
std::unique_ptr<SlabSource> syntheticVolume() {
    VolumeInfo info;
    info.dims = {256, 256, 128};
    info.name = "synthetic";
    info.path = "(synthetic volume)";
    std::vector<float> v(size_t(info.voxelCount()));
    for (int64_t k = 0; k < info.dims[2]; ++k)
        for (int64_t j = 0; j < info.dims[1]; ++j)
            for (int64_t i = 0; i < info.dims[0]; ++i) {
                const double x = (i - 128.0) / 100.0, y = (j - 128.0) / 100.0,
                             z = (k - 64.0) / 50.0;
                const double r2 = x * x + y * y + z * z;
                v[size_t((k * info.dims[1] + j) * info.dims[0] + i)] =
                    r2 < 1.0 ? float(std::round(255.0 * (1.0 - r2))) : 0.0f;
            }
    return std::make_unique<InMemoryVolume>(info, std::move(v));
}

SlabSource& volume() {
    static const std::unique_ptr<SlabSource> v = []() -> std::unique_ptr<SlabSource> {
        const std::filesystem::path engine =
            std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr";
        if (std::filesystem::exists(engine)) return readAll(*openVolume(engine));
        std::fprintf(stderr, "bench_preprocess: %s is absent; using a synthetic volume\n",
                     engine.string().c_str());
        return syntheticVolume();
    }();
    return *v;
}

void BM_Preprocess(benchmark::State& state, SamplingMethod method, bool vectorLoops = true) {
    SlabSource& source = volume();
    PreprocessOptions options;
    options.method = method;
    options.samples = roundedSampleCount(method, uint64_t(state.range(0)));
    options.slabBytes = size_t(source.info().voxelCount()) * 16 + (size_t(1) << 20);
    options.vectorLoops = vectorLoops;
    std::optional<PointCloud> cloud;
    for (auto _ : state) {
        cloud.reset();
        cloud.emplace(preprocess(source, options));
        benchmark::DoNotOptimize(cloud->positions().unorm16);
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(options.samples));
    state.SetLabel(source.info().name);
}

// The content hash of the whole volume (the first pass's one sequential
// chain, which the slice sums wait for). bytes/s = the volume's floats.
void BM_VolumeHash(benchmark::State& state) {
    SlabSource& source = volume();
    std::vector<float> samples(size_t(source.info().voxelCount()));
    source.rewind();
    if (source.read(source.info().dims[2], samples) != source.info().dims[2])
        return state.SkipWithError("the volume ended early");
    for (auto _ : state) {
        VolumeHasher h = VolumeHasher::forVolume(source.info());
        h.update(samples);
        benchmark::DoNotOptimize(h.hex());
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(samples.size() * sizeof(float)));
    state.SetLabel(source.info().name);
}
BENCHMARK(BM_VolumeHash)->Unit(benchmark::kMillisecond);

// The first pass of every sampler over the volume held in memory: its
// content hash and slice sums (scanSliceMasses).
void BM_FirstPass(benchmark::State& state) {
    SlabSource& source = volume();
    PreprocessOptions options;
    options.slabBytes = size_t(source.info().voxelCount()) * 16 + (size_t(1) << 20);
    for (auto _ : state) benchmark::DoNotOptimize(scanSliceMasses(source, options).total);
    state.SetLabel(source.info().name);
}
BENCHMARK(BM_FirstPass)->Unit(benchmark::kMillisecond)->UseRealTime();

// The quasi-Monte Carlo slice tables (prefix sums and quantile guides of
// every row) of all the volume's slices, tent kernel, as one block.
void BM_SliceTables(benchmark::State& state) {
    SlabSource& source = volume();
    const int64_t slices = source.info().dims[2];
    for (auto _ : state) {
        source.rewind();
        SliceTableWindow<KernelType::Tent> window(source, slices);
        window.require(0, slices - 1);
        benchmark::DoNotOptimize(window.find(slices - 1));
    }
    state.SetLabel(source.info().name);
}
BENCHMARK(BM_SliceTables)->Unit(benchmark::kMillisecond)->UseRealTime();

// The bit-reversal pass of quasi-Monte Carlo and hybrid preprocessing on
// 2^24 - 1 positions of 6 bytes (it is an involution, so the array is
// simply permuted again each time). bytes/s = the positions'.
void BM_BitReversal(benchmark::State& state) {
    constexpr int m = 24;
    UninitializedVector<std::byte> positions(((size_t(1) << m) - 1) * 6);
    std::fill(positions.begin(), positions.end(), std::byte(1));
    for (auto _ : state) {
        permuteBitReversed(positions, 6, m);
        benchmark::DoNotOptimize(positions.data());
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(positions.size()));
}
BENCHMARK(BM_BitReversal)->Unit(benchmark::kMillisecond)->UseRealTime();

// The first touch of a fresh 96 MiB buffer (a 16M-sample cloud): in the
// huge pages UninitializedVector maps, against 4 KiB pages from malloc.
// Nothing is kept between iterations, so every one takes its page faults.
template <bool Huge>
void BM_FirstTouch96MiB(benchmark::State& state) {
    constexpr size_t bytes = size_t(96) << 20;
    keepFreedHugePages(0);
    for (auto _ : state) {
        if constexpr (Huge) {
            UninitializedVector<unsigned char> v(bytes);
            for (size_t i = 0; i < bytes; i += 4096) v[i] = 1;
            benchmark::DoNotOptimize(v.data());
        } else {
            auto v = std::make_unique_for_overwrite<unsigned char[]>(bytes);
            for (size_t i = 0; i < bytes; i += 4096) v[i] = 1;
            benchmark::DoNotOptimize(v.get());
        }
    }
    keepFreedHugePages(size_t(512) << 20);
}
BENCHMARK_TEMPLATE(BM_FirstTouch96MiB, true)
    ->Name("BM_FirstTouch96MiB/huge_pages")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_TEMPLATE(BM_FirstTouch96MiB, false)
    ->Name("BM_FirstTouch96MiB/small_pages")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The vector x sweep of quasi-Monte Carlo sampling (conditional_x8.h) by
// itself, tent kernel: 32 samples a call mixing four rows of 256 voxels
// that stay in the L1 cache, with the row guides' ranges, and positions
// stored within 74 KiB, as a batch stores them. Its time per sample is the
// sweep's own cost, free of the cache misses and the machine's other work
// that the whole preprocessing adds; the whole of it is the x sweep's share
// in BM_Preprocess/qmc. items/s = samples/s.
void BM_SweepX8(benchmark::State& state) {
    if (!hasConditionalX8()) return state.SkipWithError("no AVX-512 on this processor");
    constexpr KernelType K = KernelType::Tent;
    constexpr int64_t nx = 256;
    // Four rows of a smooth density, slightly apart.
    std::vector<std::vector<double>> rows(4, std::vector<double>(nx + 2 * kPrefixPad, 0.0));
    SweepRows<4> sweep;
    for (int a = 0; a < 4; ++a) {
        double* p = rows[size_t(a)].data() + kPrefixPad;
        double run = 0.0;
        for (int64_t i = 0; i < nx; ++i)
            p[i] = run += 1.0 + 0.5 * std::sin(0.05 * double(i) + 0.1 * a);
        for (int64_t i = nx; i < nx + kPrefixPad; ++i) p[i] = run;
        sweep.rows[a] = p;
    }
    sweep.end = nx + KernelPieces<K>::kLastOffset;
    for (int a = 0; a < 4; ++a)
        for (int e = 0; e < CdfWindow<K>::kWidth; ++e)
            sweep.ends[a][e] = sweep.rows[a][sweep.end - CdfWindow<K>::kBack + e];
    // Each cell's range as the sampler merges the rows' own guides.
    std::vector<std::vector<int32_t>> guides(4, std::vector<int32_t>(kRowGuideCells + 1));
    const int32_t* guide[4];
    for (int a = 0; a < 4; ++a) {
        quantileGuide<K>(PrefixSeries{sweep.rows[a]}, nx, kRowGuideCells, guides[size_t(a)].data());
        guide[a] = guides[size_t(a)].data();
    }
    std::vector<PieceRange> ranges(kRowGuideCells);
    mergeGuides<K>(guide, 4, kRowGuideCells, sweep.end, ranges.data());
    sweep.ranges = ranges.data();
    sweep.cells = kRowGuideCells;
    // 32 samples at offsets 0, 37, 74, ... (mod 4096) from the call's first
    // sorted index, with offsets across their z and y pieces spread over [0, 1).
    constexpr int64_t batch = 4096;
    std::vector<uint16_t> offset(kSweepX8Lanes);
    std::vector<PieceOffsets> tau(kSweepX8Lanes);
    for (int l = 0; l < kSweepX8Lanes; ++l) {
        offset[size_t(l)] = uint16_t(l * 37 % batch);
        tau[size_t(l)] = {std::fmod(0.618034 * l, 1.0), std::fmod(0.414214 * l, 1.0)};
    }
    constexpr int64_t stretches = 256;
    std::vector<uint16_t> positions(size_t(3 * (stretches * kSweepX8Lanes + batch)));
    PositionStore store;
    store.unorm16 = positions.data();
    for (int a = 0; a < 3; ++a) {
        store.lo[a] = -1.0;
        store.inverseExtent[a] = 1.0 / 258.0;
    }
    int64_t call = 0, redone = 0;
    for (auto _ : state) {
        // Calls over 256 stretches of the batch in turn, so that the
        // fractions vary and the stores stay within 74 KiB.
        const int64_t jb = 1 + (call % stretches) * kSweepX8Lanes;
        const XSweepSamples samples{offset.data(), tau.data(), jb, 10, 10};
        redone += std::popcount(sweepXX8<K>(sweep, 24, samples, kSweepX8Lanes, store));
        ++call;
    }
    benchmark::DoNotOptimize(positions.data());
    state.SetItemsProcessed(int64_t(state.iterations()) * kSweepX8Lanes);
    state.counters["redone"] = double(redone) / double(std::max<int64_t>(call * kSweepX8Lanes, 1));
}
BENCHMARK(BM_SweepX8);

void sizes(benchmark::internal::Benchmark* b) {
    b->Arg(int64_t(1) << 20)->Arg(int64_t(1) << 24);
    b->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
}

BENCHMARK_CAPTURE(BM_Preprocess, mc, SamplingMethod::MonteCarlo)->Apply(sizes);
// The same without the AVX-512 loops (the same cloud), for their gain.
BENCHMARK_CAPTURE(BM_Preprocess, mc_scalar, SamplingMethod::MonteCarlo, false)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Preprocess, hybrid, SamplingMethod::Hybrid)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Preprocess, qmc, SamplingMethod::QuasiMonteCarlo)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Preprocess, qmc_scalar, SamplingMethod::QuasiMonteCarlo, false)->Apply(sizes);

}  // namespace
}  // namespace mcvr

int main(int argc, char** argv) {
    // As mcvr-server does: keep freed memory for the next iteration, since a
    // fresh page costs a fault on virtual machines that is dearer than the
    // work done on it, and every iteration allocates the same cloud again.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, -1);
    mcvr::keepFreedHugePages(size_t(512) << 20);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    try {
        benchmark::RunSpecifiedBenchmarks();
    } catch (const mcvr::Error& e) {
        std::fprintf(stderr, "bench_preprocess: %s\n", e.what());
        return 2;
    }
    benchmark::Shutdown();
    return 0;
}
