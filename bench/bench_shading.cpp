// Shaded rendering and preprocessing speed. Rendering: the weighted
// accumulator (three default lights, 16-bit normals looked up in the
// shading table) against the bare loop that adds the same points, 6-byte
// positions and a 2-byte octahedral normal decoded and lit by three lights,
// into an RGB float image; 1M, 4M and 16M samples into 512 x 512.
// Preprocessing: the engine CT (data/engine.nhdr) sampled by Monte Carlo,
// with and without the normal pass.
//
//   bench_shading --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/uniform_points.h"
#include "core/render/pixel_map.h"
#include "core/render/weighted_accumulator.h"
#include "core/sampling/preprocess.h"
#include "core/shading/normal_pass.h"
#include "core/shading/shading_table.h"
#include "core/util/parallel.h"
#include "core/volume_io/open_volume.h"

namespace mcvr {
namespace {

constexpr ImageSize kImage{512, 512};
constexpr int64_t kMaxPoints = int64_t(1) << 24;

/// A 256^3 volume's header with the tent kernel's frame, kMaxPoints uniform
/// positions and a random valid normal code for each.
struct Points {
    CloudHeader header;
    std::vector<uint16_t> positions;
    std::vector<uint8_t> normals;

    Points() : header(bench::uniformPointsHeader()) {
        std::mt19937_64 rng(1);
        positions = bench::uniformPositions(kMaxPoints, rng);
        normals.resize(2 * size_t(kMaxPoints));
        for (size_t i = 0; i < normals.size(); ++i) normals[i] = uint8_t(rng() % 255);
    }

    PositionBlock block(int64_t n) const {
        PositionBlock b;
        b.encoding = PositionEncoding::UNorm16;
        b.unorm16 = positions.data();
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

const Points& points() {
    static const Points p;
    return p;
}

ShadingScene threeLights() {
    ShadingScene s;
    s.lights = defaultLights();
    return validatedScene(s);
}

/// max(0, x) without a branch: GCC turns std::max of floats into a jump
/// (it keeps NaN semantics), which mispredicts on every other sample here.
inline float positivePart(float x) {
    return 0.5f * (x + std::abs(x));
}

/// The bare shaded loop: one affine map in float, a bounds check, the
/// octahedral decode, three clamped cosines times colours, three float adds.
void bareShadedLoop(const uint16_t* q, const uint8_t* nc, int64_t n, const float* m,
                    const ShadingScene& scene, float* rgb) {
    float dir[3][3], col[3][3];
    for (int l = 0; l < 3; ++l)
        for (int a = 0; a < 3; ++a) {
            dir[l][a] = float(scene.lights[size_t(l)].direction[a]);
            col[l][a] = float(scene.lights[size_t(l)].color[a]);
        }
    const float w = float(kImage.width), h = float(kImage.height);
    for (int64_t k = 0; k < n; ++k, q += 3, nc += 2) {
        const float a = q[0], b = q[1], c = q[2];
        const float x = m[0] * a + m[1] * b + m[2] * c + m[3];
        const float y = m[4] * a + m[5] * b + m[6] * c + m[7];
        if (!(x >= 0.0f && x < w && y >= 0.0f && y < h)) continue;
        // The lower hemisphere's fold without a branch (Stubbe 2017):
        // x -= sign(x) max(0, -z) is x = sign(x) (1 - |y|) where z < 0.
        float nx = nc[0] * (1.0f / 127.0f) - 1.0f, ny = nc[1] * (1.0f / 127.0f) - 1.0f;
        const float nz = 1.0f - std::abs(nx) - std::abs(ny);
        const float fold = positivePart(-nz);
        nx -= std::copysign(fold, nx);
        ny -= std::copysign(fold, ny);
        const float inv = 1.0f / std::sqrt(nx * nx + ny * ny + nz * nz);
        float s[3] = {0.0f, 0.0f, 0.0f};
        for (int l = 0; l < 3; ++l) {
            const float cosine =
                positivePart((nx * dir[l][0] + ny * dir[l][1] + nz * dir[l][2]) * inv);
            for (int ch = 0; ch < 3; ++ch) s[ch] += col[l][ch] * cosine;
        }
        float* p = rgb + 3 * (int64_t(y) * kImage.width + int64_t(x));
        p[0] += s[0];
        p[1] += s[1];
        p[2] += s[2];
    }
}

void setCounters(benchmark::State& state) {
    state.SetItemsProcessed(int64_t(state.iterations()) * state.range(0));
    state.counters["Hz"] =
        benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_ShadedBareLoop(benchmark::State& state) {
    const Points& s = points();
    const PixelMap map = PixelMap::forPositions(s.header, PositionEncoding::UNorm16, s.camera());
    const std::vector<float> m(map.m.begin(), map.m.begin() + 8);
    const ShadingScene scene = threeLights();
    const size_t values = 3 * size_t(kImage.pixels());
    std::vector<std::vector<float>> parts(static_cast<size_t>(workerCount()),
                                          std::vector<float>(values));
    std::vector<float> image(values);
    for (auto _ : state) {
        for (auto& p : parts) std::fill(p.begin(), p.end(), 0.0f);
        parallelFor(0, state.range(0), int64_t(1) << 16, [&](int w, int64_t b, int64_t e) {
            bareShadedLoop(s.positions.data() + 3 * b, s.normals.data() + 2 * b, e - b, m.data(),
                           scene, parts[size_t(w)].data());
        });
        std::copy(parts[0].begin(), parts[0].end(), image.begin());
        for (size_t w = 1; w < parts.size(); ++w)
            for (size_t i = 0; i < values; ++i) image[i] += parts[w][i];
        benchmark::DoNotOptimize(image.data());
        benchmark::ClobberMemory();
    }
    setCounters(state);
}

void renderShaded(benchmark::State& state, DepthCue cue) {
    const Points& s = points();
    const Camera camera = s.camera();
    const ShadingTable table(threeLights());
    const std::span<const uint8_t> normals(s.normals.data(), 2 * size_t(state.range(0)));
    WeightedAccumulator acc(kImage, 3);
    for (auto _ : state) {
        acc.reset();
        acc.add(s.header, s.block(state.range(0)), normals, camera, {&table, cue});
        benchmark::DoNotOptimize(acc.sums().data());
    }
    setCounters(state);
    state.counters["workers"] = workerCount();
}

void BM_ShadedRender(benchmark::State& state) {
    renderShaded(state, {});
}
void BM_ShadedRenderLinearDepth(benchmark::State& state) {
    renderShaded(state, {DepthCueKind::Linear, 1.0});
}

/// The embedded engine CT, read once.
const InMemoryVolume& engine() {
    static const std::unique_ptr<InMemoryVolume> volume = [] {
        auto file = openVolume(std::string(MCVR_SOURCE_DIR) + "/data/engine.nhdr");
        return readAll(*file);
    }();
    return *volume;
}

PreprocessOptions engineOptions(int64_t samples) {
    PreprocessOptions o;
    o.samples = uint64_t(samples);
    o.slabBytes = size_t(engine().info().voxelCount()) * 16 + (size_t(1) << 20);
    return o;
}

void BM_Preprocess(benchmark::State& state) {
    InMemoryVolume volume = engine();
    for (auto _ : state)
        benchmark::DoNotOptimize(preprocess(volume, engineOptions(state.range(0))));
    setCounters(state);
}

void BM_ShadedPreprocess(benchmark::State& state) {
    InMemoryVolume volume = engine();
    NormalPassOptions normals;
    normals.slabBytes = engineOptions(0).slabBytes;
    for (auto _ : state) {
        PointCloud cloud = preprocess(volume, engineOptions(state.range(0)));
        addNormals(cloud, volume, normals);
        benchmark::DoNotOptimize(cloud.attribute(0).data());
    }
    setCounters(state);
}

void BM_NormalPass(benchmark::State& state) {
    InMemoryVolume volume = engine();
    NormalPassOptions normals;
    normals.slabBytes = engineOptions(0).slabBytes;
    PointCloud cloud = preprocess(volume, engineOptions(state.range(0)));
    for (auto _ : state) {
        addNormals(cloud, volume, normals);
        benchmark::DoNotOptimize(cloud.attribute(0).data());
    }
    setCounters(state);
}

void sizes(benchmark::internal::Benchmark* b) {
    b->Arg(int64_t(1) << 20)->Arg(int64_t(1) << 22)->Arg(kMaxPoints);
    b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_ShadedBareLoop)->Apply(sizes);
BENCHMARK(BM_ShadedRender)->Apply(sizes);
BENCHMARK(BM_ShadedRenderLinearDepth)->Apply(sizes);
BENCHMARK(BM_Preprocess)->Apply(sizes);
BENCHMARK(BM_NormalPass)->Apply(sizes);
BENCHMARK(BM_ShadedPreprocess)->Apply(sizes);

}  // namespace
}  // namespace mcvr

BENCHMARK_MAIN();
