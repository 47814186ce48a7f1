// X-ray rendering speed: the bare projection loop (the least work a renderer
// can do per sample) against Accumulator::add on the same 6-byte points, for
// 1M, 4M and 16M samples into a 512 x 512 image. The ratio of the two is what
// the renderer pays for exact floors, perspective support and overflow safety.
//
//   bench_render --benchmark_min_time=0.1

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/render/pixel_map.h"
#include "core/util/parallel.h"

namespace mcvr {
namespace {

constexpr ImageSize kImage{512, 512};
constexpr int64_t kMaxPoints = int64_t(1) << 24;

/// A 256^3 volume's header with the tent kernel's frame, and kMaxPoints
/// independent uniform positions (so any prefix is as shuffled as the whole).
struct Scene {
    CloudHeader header;
    std::vector<uint16_t> points;

    Scene() {
        header.volume.dims = {256, 256, 256};
        header.volume.name = "bench";
        header.frame.lo = glm::dvec3(-1.0);
        header.frame.hi = glm::dvec3(256.0);
        points.resize(3 * size_t(kMaxPoints));
        std::mt19937_64 rng(1);
        for (size_t i = 0; i < points.size(); i += 4) {
            const uint64_t r = rng();
            for (size_t j = 0; j < 4 && i + j < points.size(); ++j)
                points[i + j] = uint16_t(r >> (16 * j));
        }
    }

    PositionBlock block(int64_t n) const {
        PositionBlock b;
        b.encoding = PositionEncoding::UNorm16;
        b.unorm16 = points.data();
        b.count = uint64_t(n);
        return b;
    }

    Camera camera() const {
        ViewParams view;
        view.azimuthDeg = 30;
        view.elevationDeg = 20;
        return Camera(header.volume, view, kImage);
    }
};

const Scene& scene() {
    static const Scene s;
    return s;
}

/// The bare loop: one affine map in float, a bounds check, an increment.
void bareLoop(const uint16_t* q, int64_t n, const float* m, uint32_t* image) {
    const float w = float(kImage.width), h = float(kImage.height);
    for (int64_t k = 0; k < n; ++k, q += 3) {
        const float a = q[0], b = q[1], c = q[2];
        const float x = m[0] * a + m[1] * b + m[2] * c + m[3];
        const float y = m[4] * a + m[5] * b + m[6] * c + m[7];
        if (x >= 0.0f && x < w && y >= 0.0f && y < h)
            ++image[int64_t(y) * kImage.width + int64_t(x)];
    }
}

std::vector<float> floatMap(const Scene& s) {
    const PixelMap map = PixelMap::forPositions(s.header, PositionEncoding::UNorm16, s.camera());
    return std::vector<float>(map.m.begin(), map.m.begin() + 8);
}

void setCounters(benchmark::State& state) {
    state.SetItemsProcessed(int64_t(state.iterations()) * state.range(0));
    state.counters["Hz"] =
        benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_BareLoopSingleThread(benchmark::State& state) {
    const Scene& s = scene();
    const std::vector<float> m = floatMap(s);
    std::vector<uint32_t> image(size_t(kImage.pixels()));
    for (auto _ : state) {
        std::fill(image.begin(), image.end(), 0u);
        bareLoop(s.points.data(), state.range(0), m.data(), image.data());
        benchmark::DoNotOptimize(image.data());
        benchmark::ClobberMemory();
    }
    setCounters(state);
}

void BM_BareLoopAllThreads(benchmark::State& state) {
    const Scene& s = scene();
    const std::vector<float> m = floatMap(s);
    const size_t pixels = size_t(kImage.pixels());
    std::vector<std::vector<uint32_t>> parts(static_cast<size_t>(workerCount()),
                                             std::vector<uint32_t>(pixels));
    std::vector<uint32_t> image(pixels);
    for (auto _ : state) {
        for (auto& p : parts) std::fill(p.begin(), p.end(), 0u);
        parallelFor(0, state.range(0), int64_t(1) << 16, [&](int w, int64_t b, int64_t e) {
            bareLoop(s.points.data() + 3 * b, e - b, m.data(), parts[size_t(w)].data());
        });
        std::copy(parts[0].begin(), parts[0].end(), image.begin());
        for (size_t w = 1; w < parts.size(); ++w)
            for (size_t i = 0; i < pixels; ++i) image[i] += parts[w][i];
        benchmark::DoNotOptimize(image.data());
        benchmark::ClobberMemory();
    }
    setCounters(state);
}

void BM_AccumulatorAdd(benchmark::State& state) {
    const Scene& s = scene();
    const Camera camera = s.camera();
    const PositionBlock block = s.block(state.range(0));
    Accumulator acc(kImage);
    for (auto _ : state) {
        acc.reset();
        acc.add(s.header, block, camera);
        benchmark::DoNotOptimize(acc.counts().data());
    }
    setCounters(state);
    state.counters["workers"] = workerCount();
}

void sizes(benchmark::internal::Benchmark* b) {
    b->Arg(int64_t(1) << 20)->Arg(int64_t(1) << 22)->Arg(kMaxPoints);
    b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_BareLoopSingleThread)->Apply(sizes);
BENCHMARK(BM_BareLoopAllThreads)->Apply(sizes);
BENCHMARK(BM_AccumulatorAdd)->Apply(sizes);

}  // namespace
}  // namespace mcvr

BENCHMARK_MAIN();
