// Set-coded chunks (format version 2): how small and how fast.
//
//   bench_chunks --table [VOLUME...]   bytes per sample of set-coded chunks of
//       4K, 64K and 1M samples at 1/4 and 1/8 voxel, for each volume (default:
//       engine, foot and cthead from the shared data), against 16-bit positions
//       (6 bytes), sorted differences as LEB128 varints (alone, and then zstd
//       -19) and the entropy bound H(voxel) + sub-voxel bits - log2(n!) / n.
//   bench_chunks [--benchmark_...]     decode speed on one and two threads, and
//       decode + render of 16M engine samples at 512^2 against rendering the
//       same samples stored as 16-bit positions.

#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/set_chunk.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/sampling/preprocess.h"
#include "core/volume/open_volume.h"

namespace mcvr {
namespace {

const std::filesystem::path kSharedData = MCVR_SHARED_DATA;
const std::filesystem::path kEngine = std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr";

// ---- The table --------------------------------------------------------------

// Entropy in bits of the voxel choice: p_v = f_v / sum f.
double voxelEntropy(const InMemoryVolume& volume) {
    double total = 0.0, h = 0.0;
    for (const float f : volume.samples()) total += f;
    for (const float f : volume.samples())
        if (f > 0) h -= f / total * std::log2(f / total);
    return h;
}

double log2Factorial(double n) {
    return std::lgamma(n + 1.0) / std::log(2.0);
}

void putVarint(uint64_t v, std::vector<uint8_t>& out) {
    for (; v >= 0x80; v >>= 7) out.push_back(uint8_t(v | 0x80));
    out.push_back(uint8_t(v));
}

struct Sizes {
    double setCoded = 0, varint = 0, varintZstd = 0;
};

// Bytes per sample of each coding over whole chunks of n samples of `cloud`.
Sizes measure(const PointCloud& cloud, double precision, uint32_t n) {
    CloudHeader h = cloud.header();
    h.chunkCoding = ChunkCoding::Set;
    h.precision = precision;
    h.chunkSamples = n;
    h.chunkSchedule.clear();
    h.formatVersion = 2;
    const PositionGrid grid(h);
    const uint64_t chunks = cloud.size() / n;
    Sizes s;
    for (uint64_t c = 0; c < chunks; ++c) {
        s.setCoded += double(encodeChunk(h, cloud, c * n, n).size());
        std::vector<uint64_t> codes(n);
        for (uint32_t i = 0; i < n; ++i) codes[i] = grid.codeOf(&cloud.float32()[3 * (c * n + i)]);
        std::sort(codes.begin(), codes.end());
        std::vector<uint8_t> varints;
        for (uint32_t i = 0; i < n; ++i) putVarint(codes[i] - (i ? codes[i - 1] : 0), varints);
        std::vector<uint8_t> packed(ZSTD_compressBound(varints.size()));
        s.varint += double(varints.size());
        s.varintZstd +=
            double(ZSTD_compress(packed.data(), packed.size(), varints.data(), varints.size(), 19));
    }
    const double samples = double(chunks * n);
    return {s.setCoded / samples, s.varint / samples, s.varintZstd / samples};
}

void printTable(const std::vector<std::filesystem::path>& volumes, uint64_t samples) {
    std::printf("bytes per sample; set-coded includes each chunk's 16 bytes of framing\n");
    std::printf("%-8s %9s %7s %6s %8s %12s %9s %7s\n", "volume", "precision", "chunk", "16-bit",
                "varint", "varint+zstd", "set-coded", "bound");
    for (const auto& path : volumes) {
        auto source = openVolume(path);
        const auto volume = readAll(*source);
        PreprocessOptions o;
        o.samples = samples;
        o.positions = PositionEncoding::Float32;  // exact, so that each precision cuts it anew
        o.chunkSamples = 1 << 20;
        const PointCloud cloud = preprocess(*volume, o);
        const double hVoxel = voxelEntropy(*volume);
        for (const double p : {0.25, 0.125})
            for (const uint32_t n : {4096u, 65536u, 1u << 20}) {
                const Sizes s = measure(cloud, p, n);
                const double bound =
                    (hVoxel + 3 * std::log2(1 / p) - log2Factorial(n) / double(n)) / 8;
                std::printf("%-8s %9s %7s %6.2f %8.3f %12.3f %9.3f %7.3f\n",
                            volume->info().name.c_str(), p == 0.25 ? "1/4" : "1/8",
                            n == 4096    ? "4K"
                            : n == 65536 ? "64K"
                                         : "1M",
                            6.0, s.varint, s.varintZstd, s.setCoded, bound);
                std::fflush(stdout);
            }
    }
}

// ---- The benchmarks ---------------------------------------------------------

constexpr ImageSize kImage{512, 512};

// 16M engine samples: set-coded chunks of 64K at 1/4 voxel, and the same
// samples as a plain in-memory cloud of 16-bit positions.
struct Scene {
    CloudHeader header;
    std::vector<std::vector<uint8_t>> chunks;
    PointCloud plain{CloudHeader{}};

    Scene() {
        auto source = openVolume(kEngine);
        PreprocessOptions o;
        o.samples = uint64_t(1) << 24;
        o.coding = ChunkCoding::Set;
        PointCloud cloud = preprocess(*source, o);
        header = cloud.header();
        for (uint64_t c = 0; c < chunkCount(header); ++c)
            chunks.push_back(encodeChunk(header, cloud, firstSampleOfChunk(header, c),
                                         chunkSampleCount(header, c)));
        plain = std::move(cloud);
    }

    Camera camera() const { return Camera(header.volume, ViewParams{}, kImage); }
    uint64_t bytes() const {
        uint64_t b = 0;
        for (const auto& c : chunks) b += c.size();
        return b;
    }
};

const Scene& scene() {
    static const Scene s;
    return s;
}

// Runs work(chunk index, decoded chunk, thread) over every chunk on `threads`
// threads, chunk c on thread c % threads.
template <typename Work>
void overChunks(const Scene& s, int threads, Work&& work) {
    const ChunkDecoder decoder(s.header);
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
            DecodedChunk chunk;
            for (size_t c = size_t(t); c < s.chunks.size(); c += size_t(threads)) {
                decoder.decode(s.chunks[c], c, chunk);
                work(chunk, t);
            }
        });
    for (auto& thread : pool) thread.join();
}

void BM_Decode(benchmark::State& state) {
    const Scene& s = scene();
    const int threads = int(state.range(0));
    for (auto _ : state)
        overChunks(s, threads, [](const DecodedChunk& chunk, int) {
            benchmark::DoNotOptimize(chunk.unorm16.data());
        });
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.header.sampleCount));
    state.counters["bytes/sample"] = double(s.bytes()) / double(s.header.sampleCount);
}
BENCHMARK(BM_Decode)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// What a streaming client does: decode each chunk and add it to its image.
void BM_DecodeAndRender(benchmark::State& state) {
    const Scene& s = scene();
    const int threads = int(state.range(0));
    const Camera camera = s.camera();
    for (auto _ : state) {
        std::vector<Accumulator> images(size_t(threads), Accumulator{kImage});
        overChunks(s, threads, [&](const DecodedChunk& chunk, int t) {
            images[size_t(t)].add(s.header, chunk.positions(), camera);
        });
        benchmark::DoNotOptimize(images[0].counts().data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.header.sampleCount));
}
BENCHMARK(BM_DecodeAndRender)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// The same samples as 16-bit positions in memory, rendered by the library
// on every core: the cost set coding must not exceed.
void BM_RenderUnorm16(benchmark::State& state) {
    const Scene& s = scene();
    const Camera camera = s.camera();
    Accumulator image(kImage);
    for (auto _ : state) {
        image.reset();
        image.add(s.header, s.plain.positions(), camera);
        benchmark::DoNotOptimize(image.counts().data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.header.sampleCount));
}
BENCHMARK(BM_RenderUnorm16)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// The decoded samples, whole, in curve order: what sorting alone does to rendering.
void BM_RenderCurveOrder(benchmark::State& state) {
    const Scene& s = scene();
    const Camera camera = s.camera();
    PointCloud sorted = s.plain;
    const ChunkDecoder decoder(s.header);
    DecodedChunk chunk;
    for (size_t c = 0; c < s.chunks.size(); ++c) {
        decoder.decode(s.chunks[c], c, chunk);
        std::copy(chunk.unorm16.begin(), chunk.unorm16.end(),
                  sorted.unorm16().begin() + 3 * long(firstSampleOfChunk(s.header, c)));
    }
    Accumulator image(kImage);
    for (auto _ : state) {
        image.reset();
        image.add(s.header, sorted.positions(), camera);
        benchmark::DoNotOptimize(image.counts().data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.header.sampleCount));
}
BENCHMARK(BM_RenderCurveOrder)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

}  // namespace
}  // namespace mcvr

int main(int argc, char** argv) {
    if (argc >= 2 && std::strcmp(argv[1], "--table") == 0) {
        std::vector<std::filesystem::path> volumes(argv + 2, argv + argc);
        if (volumes.empty())
            for (const char* name : {"engine.nhdr", "foot.nhdr", "cthead.nhdr"})
                volumes.push_back(mcvr::kSharedData / name);
        mcvr::printTable(volumes, uint64_t(4) << 20);
        return 0;
    }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
