// Set-coded chunks (format version 2): how small and how fast.
//
//   bench_chunks --table [VOLUME...]   bytes per sample of set-coded chunks of
//       4K, 64K and 1M samples at 1/4 and 1/8 voxel, for each volume (default:
//       engine, foot and cthead from the shared data), against 16-bit positions
//       (6 bytes), sorted differences as LEB128 varints (alone, and then zstd
//       -19 where the build found libzstd) and the entropy bound H(voxel) +
//       sub-voxel bits - log2(n!) / n.
//   bench_chunks [--benchmark_...]     decode speed on one and two threads, and
//       decode + render of 16M engine samples at 512^2 against rendering the
//       same samples stored as 16-bit positions.

#ifdef MCVR_HAVE_ZSTD
#include <zstd.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/set_chunk.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/sampling/preprocess.h"
#include "core/util/parallel.h"
#include "core/volume_io/open_volume.h"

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

// Bytes of `bytes` after zstd -19, or NaN in a build without libzstd.
double zstdBytes([[maybe_unused]] const std::vector<uint8_t>& bytes) {
#ifdef MCVR_HAVE_ZSTD
    std::vector<uint8_t> packed(ZSTD_compressBound(bytes.size()));
    return double(ZSTD_compress(packed.data(), packed.size(), bytes.data(), bytes.size(), 19));
#else
    return std::nan("");
#endif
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
        s.varint += double(varints.size());
        s.varintZstd += zstdBytes(varints);
    }
    const double samples = double(chunks * n);
    return {s.setCoded / samples, s.varint / samples, s.varintZstd / samples};
}

void printTable(const std::vector<std::filesystem::path>& volumes, uint64_t samples) {
    std::printf("bytes per sample; set-coded includes each chunk's 16 bytes of framing\n");
#ifndef MCVR_HAVE_ZSTD
    std::printf("varint+zstd: absent, this build found no libzstd (Debian: libzstd-dev)\n");
#endif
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

// 16M engine samples: set-coded chunks of `chunkSamples` at 1/4 voxel, and
// the same samples as a plain in-memory cloud of 16-bit positions.
struct Scene {
    CloudHeader header;
    std::vector<std::vector<uint8_t>> chunks;
    std::vector<ChunkBytes> refs;
    PointCloud plain{CloudHeader{}};

    explicit Scene(uint32_t chunkSamples) {
        auto source = openVolume(kEngine);
        PreprocessOptions o;
        o.samples = uint64_t(1) << 24;
        o.coding = ChunkCoding::Set;
        o.chunkSamples = chunkSamples;
        PointCloud cloud = preprocess(*source, o);
        header = cloud.header();
        for (uint64_t c = 0; c < chunkCount(header); ++c)
            chunks.push_back(encodeChunk(header, cloud, firstSampleOfChunk(header, c),
                                         chunkSampleCount(header, c)));
        for (size_t c = 0; c < chunks.size(); ++c) refs.push_back({chunks[c], c});
        plain = std::move(cloud);
    }

    Camera camera() const { return Camera(header.volume, ViewParams{}, kImage); }
    uint64_t bytes() const {
        uint64_t b = 0;
        for (const auto& c : chunks) b += c.size();
        return b;
    }
};

// Benchmark argument 0 is the chunk size in samples.
const Scene& scene(const benchmark::State& state) {
    static std::map<int64_t, Scene> scenes;
    const int64_t n = state.range(0);
    auto it = scenes.find(n);
    if (it == scenes.end()) it = scenes.try_emplace(n, uint32_t(n)).first;
    return it->second;
}

void setItems(benchmark::State& state, const Scene& s) {
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.header.sampleCount));
}

// Runs work(chunk index, thread) over every chunk on `threads` threads,
// chunk c on thread c % threads.
template <typename Work>
void overChunks(const Scene& s, int threads, Work&& work) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
            for (size_t c = size_t(t); c < s.chunks.size(); c += size_t(threads)) work(c, t);
        });
    for (auto& thread : pool) thread.join();
}

// Decoding whole chunks into DecodedChunk storage (what CloudReader does).
void BM_Decode(benchmark::State& state) {
    const Scene& s = scene(state);
    const int threads = int(state.range(1));
    const ChunkDecoder decoder(s.header);
    for (auto _ : state)
        overChunks(s, threads, [&](size_t c, int) {
            DecodedChunk chunk;
            decoder.decode(s.chunks[c], c, chunk);
            benchmark::DoNotOptimize(chunk.unorm16.data());
        });
    setItems(state, s);
    state.counters["bytes/sample"] = double(s.bytes()) / double(s.header.sampleCount);
}

// Decoding alone, in the batches the fused renderer projects from.
void BM_DecodeBatches(benchmark::State& state) {
    const Scene& s = scene(state);
    const int threads = int(state.range(1));
    const ChunkDecoder decoder(s.header);
    for (auto _ : state)
        overChunks(s, threads, [&](size_t c, int) {
            decoder.visitPositions(s.chunks[c], c, [](const PositionBlock& block) {
                benchmark::DoNotOptimize(block.unorm16[3 * block.count - 1]);
            });
        });
    setItems(state, s);
}

// Decode then render: each chunk decoded whole, then added to the image.
void BM_DecodeThenRender(benchmark::State& state) {
    const Scene& s = scene(state);
    const Camera camera = s.camera();
    const ChunkDecoder decoder(s.header);
    const int threads = workerCount();
    for (auto _ : state) {
        std::vector<Accumulator> images(size_t(threads), Accumulator{kImage});
        overChunks(s, threads, [&](size_t c, int t) {
            DecodedChunk chunk;
            decoder.decode(s.chunks[c], c, chunk);
            images[size_t(t)].add(s.header, chunk.positions(), camera);
        });
        benchmark::DoNotOptimize(images[0].counts().data());
    }
    setItems(state, s);
}

// Decode straight into the image (Accumulator::addChunks), on every core.
void BM_DecodeIntoImage(benchmark::State& state) {
    const Scene& s = scene(state);
    const Camera camera = s.camera();
    const ChunkDecoder decoder(s.header);
    Accumulator image(kImage);
    for (auto _ : state) {
        image.reset();
        image.addChunks(decoder, s.refs, camera);
        benchmark::DoNotOptimize(image.counts().data());
    }
    setItems(state, s);
}

// The same samples as 16-bit positions in memory, rendered by the library
// on every core: the cost set coding must not exceed.
void BM_RenderUnorm16(benchmark::State& state) {
    const Scene& s = scene(state);
    const Camera camera = s.camera();
    Accumulator image(kImage);
    for (auto _ : state) {
        image.reset();
        image.add(s.header, s.plain.positions(), camera);
        benchmark::DoNotOptimize(image.counts().data());
    }
    setItems(state, s);
}

// The decoded samples, whole, in curve order: what sorting alone does to rendering.
void BM_RenderCurveOrder(benchmark::State& state) {
    const Scene& s = scene(state);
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
    setItems(state, s);
}

constexpr int64_t k64K = 1 << 16, k1M = 1 << 20;

void perChunkSizeAndThreads(benchmark::internal::Benchmark* b) {
    b->ArgNames({"chunk", "threads"});
    for (const int64_t n : {k64K, k1M})
        for (const int64_t t : {1, 2}) b->Args({n, t});
    b->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
}

void perChunkSize(benchmark::internal::Benchmark* b) {
    b->ArgNames({"chunk"})->Arg(k64K)->Arg(k1M);
    b->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
}

BENCHMARK(BM_Decode)->Apply(perChunkSizeAndThreads);
BENCHMARK(BM_DecodeBatches)->Apply(perChunkSizeAndThreads);
BENCHMARK(BM_DecodeThenRender)->Apply(perChunkSize);
BENCHMARK(BM_DecodeIntoImage)->Apply(perChunkSize);
BENCHMARK(BM_RenderUnorm16)
    ->ArgNames({"chunk"})
    ->Arg(k64K)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_RenderCurveOrder)->Apply(perChunkSize);

// Keeps the medians of the repetitions, then prints decode + render beside
// the render of 16-bit positions, with their ratio, in CPU and wall time.
class RatioReporter : public benchmark::ConsoleReporter {
  public:
    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& run : runs)
            if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median")
                medians_[run.run_name.str()] = run;
    }

    void Finalize() override {
        ConsoleReporter::Finalize();
        const Run* base = find("BM_RenderUnorm16/chunk:65536");
        if (!base) return;
        std::printf("\n16M engine samples at 512x512, %d threads, medians:\n", workerCount());
        std::printf("%-36s %9s %9s %9s %9s\n", "", "CPU ms", "wall ms", "CPU x", "wall x");
        row("render 16-bit positions", *base, *base);
        for (const char* name :
             {"BM_DecodeThenRender", "BM_DecodeIntoImage", "BM_RenderCurveOrder"})
            for (const char* chunk : {"65536", "1048576"})
                if (const Run* r = find(std::string(name) + "/chunk:" + chunk))
                    row(std::string(name + 3) + " " + (chunk[0] == '6' ? "64K" : "1M"), *r, *base);
        std::printf("%-36s %12s\n", "decode alone", "samples/s (CPU time)");
        for (const auto& [key, run] : medians_)
            if (key.rfind("BM_Decode/", 0) == 0 || key.rfind("BM_DecodeBatches/", 0) == 0)
                std::printf("%-36s %10.0fM\n", key.c_str() + 3,
                            double(run.counters.at("items_per_second")) / 1e6);
    }

  private:
    const Run* find(const std::string& name) const {
        const auto it = medians_.find(name + "/process_time");
        return it == medians_.end() ? nullptr : &it->second;
    }

    static void row(const std::string& name, const Run& r, const Run& base) {
        const double cpu = r.GetAdjustedCPUTime(), wall = r.GetAdjustedRealTime();
        std::printf("%-36s %9.1f %9.1f %9.2f %9.2f\n", name.c_str(), cpu, wall,
                    cpu / base.GetAdjustedCPUTime(), wall / base.GetAdjustedRealTime());
    }

    std::map<std::string, Run> medians_;
};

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
    // The ratio table goes with the console format; --benchmark_format=json
    // or csv gets the library's own reporter, as in the other benchmarks.
    bool console = true;
    for (int i = 1; i < argc; ++i)
        if (std::strncmp(argv[i], "--benchmark_format=", 19) == 0)
            console = std::strcmp(argv[i] + 19, "console") == 0;
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    mcvr::RatioReporter reporter;
    if (console)
        benchmark::RunSpecifiedBenchmarks(&reporter);
    else
        benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
