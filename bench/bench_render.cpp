// X-ray rendering speed: the bare projection loop (core/render/bare_loop.h:
// blocks of branch-free float indices, an extra slot outside, one image a
// worker) against Accumulator::add on the same 6-byte points, 16M samples
// into images of 256^2, 512^2 and 2048^2, orthographic and perspective
// (at the same scale in the plane of the origin); and the block projection
// alone. The ratio of Accumulator::add to the bare loop is what the
// renderer pays for exact floors, perspective and overflow safety. And the
// coarse projection of a residual cloud (coarse_projection.h) of the
// embedded engine at 512^2, azimuth 30, elevation 20: its default lattice
// at K = 2, 4, 8, orthographic and perspective, and at K = 4 the exact ray
// through every pixel it falls back to; at 256^2 and elevation 0 (the thin
// clients' views, face_projection.h) from a field made once, as the server
// keeps it, and the making of that field.
//
//   bench_render --benchmark_min_time=0.1
//   bench_render --benchmark_filter=Coarse --benchmark_repetitions=9

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/uniform_points.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/render/accumulator.h"
#include "core/render/bare_loop.h"
#include "core/render/camera.h"
#include "core/render/coarse_projection.h"
#include "core/render/pixel_indices.h"
#include "core/render/pixel_map.h"
#include "core/util/parallel.h"
#include "core/volume_io/open_volume.h"

namespace mcvr {
namespace {

constexpr int64_t kPoints = int64_t(1) << 24;

/// A 256^3 volume's header with the tent kernel's frame, and kPoints
/// independent uniform positions (as shuffled as a cloud's).
struct Scene {
    CloudHeader header;
    std::vector<uint16_t> points;

    Scene() : header(bench::uniformPointsHeader()) {
        std::mt19937_64 rng(1);
        points = bench::uniformPositions(kPoints, rng);
    }

    PositionBlock block() const {
        PositionBlock b;
        b.encoding = PositionEncoding::UNorm16;
        b.unorm16 = points.data();
        b.count = uint64_t(kPoints);
        return b;
    }

    /// Azimuth 30, elevation 20 at `side`^2; perspective at distance 3 with
    /// the orthographic window's scale in the plane of the origin.
    Camera camera(int side, bool perspective) const {
        ViewParams view;
        view.azimuthDeg = 30;
        view.elevationDeg = 20;
        view.perspective = perspective;
        view.fovDeg = 2.0 * std::atan(1.0 / view.distance) * 180.0 / M_PI;
        return Camera(header.volume, view, {side, side});
    }
};

const Scene& scene() {
    static const Scene s;
    return s;
}

void setCounters(benchmark::State& state) {
    state.SetItemsProcessed(int64_t(state.iterations()) * kPoints);
    state.counters["Hz"] =
        benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["workers"] = workerCount();
}

// Argument 0: the image side.
void BM_BareLoop(benchmark::State& state) {
    const Scene& s = scene();
    const Camera camera = s.camera(int(state.range(0)), false);
    const PixelMap map = PixelMap::forPositions(s.header, PositionEncoding::UNorm16, camera);
    BareProjectionLoop loop;
    std::vector<uint32_t> image;
    for (auto _ : state) {
        loop.run(s.points.data(), uint64_t(kPoints), map, camera.size(), image);
        benchmark::DoNotOptimize(image.data());
    }
    setCounters(state);
}

// Arguments: the image side, then 1 for perspective.
void BM_AccumulatorAdd(benchmark::State& state) {
    const Scene& s = scene();
    const Camera camera = s.camera(int(state.range(0)), state.range(1) != 0);
    Accumulator acc(camera.size());
    for (auto _ : state) {
        acc.reset();
        acc.add(s.header, s.block(), camera);
        benchmark::DoNotOptimize(acc.counts().data());
    }
    setCounters(state);
}

// The projection of 512-sample blocks to pixel indices alone, one thread,
// on points that stay in the caches. Arguments as BM_AccumulatorAdd.
void BM_PixelIndices(benchmark::State& state) {
    const Scene& s = scene();
    const Camera camera = s.camera(int(state.range(0)), state.range(1) != 0);
    const PixelIndexer indexer(PixelMap::forPositions(s.header, PositionEncoding::UNorm16, camera),
                               camera.size());
    constexpr int kBlocks = 256;
    std::vector<uint32_t> index(kPixelBlock);
    for (auto _ : state)
        for (int b = 0; b < kBlocks; ++b) {
            indexer.project(s.points.data() + 3 * size_t(b) * kPixelBlock, kPixelBlock,
                            index.data());
            benchmark::DoNotOptimize(index.data());
        }
    state.SetItemsProcessed(int64_t(state.iterations()) * kBlocks * kPixelBlock);
}

/// The engine's coarse grid at factor K and a residual header for it.
struct CoarseScene {
    CoarseGrid grid;
    CloudHeader header;
};

const CoarseScene& coarseScene(int factor) {
    static std::map<int, CoarseScene> scenes;
    auto [it, fresh] = scenes.try_emplace(factor);
    if (fresh) {
        auto source = openVolume(std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr");
        const auto volume = readAll(*source);
        it->second.grid = fitCoarseGrid(*volume, factor, CoarseFit::TentMean);
        it->second.header.volume = volume->info();
        ResidualFields r;
        r.factor = factor;
        for (const float v : volume->samples()) r.densityMass += v;
        it->second.header.residual = r;
    }
    return it->second;
}

// Arguments: K, then 1 for perspective.
void timeCoarseProjection(benchmark::State& state, const CoarseProjectionOptions& options) {
    const CoarseScene& s = coarseScene(int(state.range(0)));
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = 20;
    view.perspective = state.range(1) != 0;
    const Camera camera(s.header.volume, view, {512, 512});
    for (auto _ : state)
        benchmark::DoNotOptimize(coarseProjection(s.grid, s.header, camera, options));
    state.counters["workers"] = workerCount();
    state.counters["step"] = options.rule == CoarseRule::PixelRule
                                 ? 1
                                 : coarseLatticeStep(camera, s.header.volume, s.grid.factor);
}

void BM_CoarseProjection(benchmark::State& state) {
    timeCoarseProjection(state, {});
}

void BM_CoarseProjectionRayAPixel(benchmark::State& state) {
    timeCoarseProjection(state, {.rule = CoarseRule::PixelRule});
}

// Arguments: K, azimuth; 256^2 at elevation 0, the thin clients' views
// (bench/http/render_distinct_views.lua).
void BM_CoarseProjectionThin(benchmark::State& state) {
    const CoarseScene& s = coarseScene(int(state.range(0)));
    ViewParams view;
    view.azimuthDeg = double(state.range(1));
    const Camera camera(s.header.volume, view, {256, 256});
    const CoarseField field(s.grid);
    coarseProjection(field, s.header, camera);
    for (auto _ : state) benchmark::DoNotOptimize(coarseProjection(field, s.header, camera));
    state.counters["workers"] = workerCount();
}

void BM_CoarseField(benchmark::State& state) {
    const CoarseScene& s = coarseScene(int(state.range(0)));
    for (auto _ : state) {
        const CoarseField field(s.grid);
        benchmark::DoNotOptimize(field.at(1, 1, 1));
    }
}

void sides(benchmark::internal::Benchmark* b) {
    for (int64_t side : {256, 512, 2048}) b->Arg(side);
    b->Unit(benchmark::kMillisecond)->UseRealTime();
}

void sidesAndProjections(benchmark::internal::Benchmark* b) {
    b->ArgNames({"side", "perspective"});
    for (int64_t side : {256, 512, 2048})
        for (int64_t perspective : {0, 1}) b->Args({side, perspective});
    b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_BareLoop)->Apply(sides);
BENCHMARK(BM_AccumulatorAdd)->Apply(sidesAndProjections);
BENCHMARK(BM_PixelIndices)->Apply(sidesAndProjections)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoarseProjection)
    ->ArgNames({"K", "perspective"})
    ->ArgsProduct({{2, 4, 8}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CoarseProjectionRayAPixel)
    ->ArgNames({"K", "perspective"})
    ->ArgsProduct({{4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CoarseProjectionThin)
    ->ArgNames({"K", "azimuth"})
    ->ArgsProduct({{2, 4, 8}, {0, 30, 61}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CoarseField)
    ->ArgName("K")
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace mcvr

BENCHMARK_MAIN();
