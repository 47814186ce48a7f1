// mcvr-server eval-bytes VOLUME --out DIR: accuracy against the bytes a
// remote viewer receives, the chart that decides when streaming points pays.
// For one view and for an orbit of views, each way of getting an image to a
// client is measured by the RMS error of the client's image against the
// exact image (gray levels of Eq. 15) and the bytes it has received:
//
//   points16    a version-1 cloud (16-bit positions), whole chunks;
//   points_float32  the same with float32 positions (12 bytes a sample);
//   points_set  a version-2 cloud (set-coded at a quarter of a pixel, chunks
//               4K..64K);
//   points_residual  a residual cloud of --residual K, set-coded as points_set
//               in chunks of 4K..16K, after its coarse section; its rows start
//               where both signs have samples;
//               a cloud serves every view, so its bytes do not grow with them;
//   volume      the volume compressed (zlib at gzip's default level 6, at full, half and
//               quarter resolution), then ray cast by the client (trilinear,
//               step 0.5 voxel);
//   png         one server-rendered 8-bit PNG per view at each sample count;
//   png_progressive  the PNGs of every doubling up to that count, as a
//               progressive image stream sends them.
//
// Rows go to DIR/bytes.csv, the chart to DIR/bytes_vs_error.png
// (bench/plot_bytes.py).

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli/command_options.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/cloud/image_target.h"
#include "core/cloud/residual_fields.h"
#include "core/cloud/set_chunk.h"
#include "core/image/image_io.h"
#include "core/image/image_metrics.h"
#include "core/reference/ray_caster.h"
#include "core/reference/reference_image.h"
#include "core/render/coarse_projection.h"
#include "core/render/film.h"
#include "core/render/residual_film.h"
#include "core/sampling/preprocess.h"
#include "core/sampling/residual_preprocess.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/parse.h"
#include "core/util/progress_bar.h"
#include "eval/chart_script.h"
#include "eval/eval_commands.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;

struct Row {
    std::string transport;
    int views = 1;
    uint64_t samples = 0;  ///< 0 for the volume transport
    std::string parameter;
    uint64_t bytes = 0;
    double rmsGray = 0.0;
};

struct View {
    Camera camera;
    std::vector<double> reference;
};

/// RMS over all pixels of all views: per-view mean squares, averaged.
double pooledRms(const std::vector<double>& meanSquares) {
    double sum = 0.0;
    for (const double m : meanSquares) sum += m;
    return std::sqrt(sum / double(meanSquares.size()));
}

double squared(double v) {
    return v * v;
}

/// The intensity a client reads back from an Eq. 15 image: each gray level
/// stands for the middle of its interval.
std::vector<float> dequantize(const std::vector<uint8_t>& gray, double scale) {
    std::vector<float> out(gray.size());
    for (size_t i = 0; i < gray.size(); ++i) out[i] = float((gray[i] + 0.5) / scale);
    return out;
}

uint64_t pngBytes(const std::vector<uint8_t>& gray, ImageSize size, const fs::path& scratch) {
    writeImage8(scratch.string(), gray, size);
    return fs::file_size(scratch);
}

/// Sample counts after each whole chunk of the cloud, and the file's bytes
/// up to and including that chunk.
struct ChunkLevels {
    std::vector<uint64_t> samples, bytes;
};

ChunkLevels chunkLevels(const fs::path& file) {
    CloudReader reader(file);
    ChunkLevels levels;
    // The header and, for a residual cloud, its coarse section: what a
    // stream sends before the first chunk.
    uint64_t bytes = fs::file_size(file) - reader.bytesRemaining().value();
    DecodedChunk chunk;
    while (reader.next(chunk)) {
        bytes += reader.lastChunkBytes();
        levels.samples.push_back(reader.samplesRead());
        levels.bytes.push_back(bytes);
    }
    return levels;
}

class BytesEvaluation {
  public:
    BytesEvaluation(InMemoryVolume& volume, std::vector<View> views, ImageSize size,
                    double brightness, fs::path out)
        : volume_(volume),
          views_(std::move(views)),
          size_(size),
          brightness_(brightness),
          scale_(grayScale(size, brightness)),
          out_(std::move(out)) {}

    void points(const std::string& transport, const PreprocessOptions& options) {
        const fs::path file = out_ / (transport + ".mcpc");
        std::printf("%-16s preprocessing %s samples\n", transport.c_str(),
                    formatCount(options.samples).c_str());
        saveCloud(file, preprocess(volume_, options));
        const ChunkLevels levels = chunkLevels(file);
        const PointCloud cloud = readCloud(file);
        FilmSettings xray;
        xray.size = size_;
        xray.brightness = brightness_;
        std::vector<Film> images;
        for (size_t v = 0; v < views_.size(); ++v) images.emplace_back(cloud.header(), xray);
        std::vector<uint64_t> progressivePng(views_.size(), 0);
        uint64_t done = 0, nextLevel = 4096;
        ProgressBar bar(transport);
        for (size_t c = 0; c < levels.samples.size(); ++c) {
            const uint64_t end = levels.samples[c];
            for (size_t v = 0; v < views_.size(); ++v)
                images[v].addSamples(cloud, done, end, views_[v].camera);
            done = end;
            bar.update(double(c + 1) / double(levels.samples.size()), formatCount(done));
            if (done < nextLevel && c + 1 < levels.samples.size()) continue;
            while (nextLevel <= done) nextLevel *= 2;
            measureLevel(transport, images, levels.bytes[c], progressivePng,
                         transport == "points16");
        }
        bar.finish();
        fs::remove(file);
    }

    /// A residual cloud of factor K, set-coded as `options` say, received
    /// whole chunk by whole chunk after its coarse section; its image is the
    /// grid's projection plus the signed samples, measured from the first
    /// chunk that gives both signs samples.
    void residual(int factor, const PreprocessOptions& options) {
        const std::string transport = "points_residual";
        const fs::path file = out_ / (transport + ".mcpc");
        std::printf("%-16s preprocessing %s samples, K = %d\n", transport.c_str(),
                    formatCount(options.samples).c_str(), factor);
        {
            const ResidualCloud rc = preprocessResidual(volume_, options, factor);
            saveCloud(file, rc.cloud, {}, &rc.coarse);
        }
        const ChunkLevels levels = chunkLevels(file);
        const CoarseGrid grid = *CloudReader(file).coarse();
        const PointCloud cloud = readCloud(file);
        std::vector<ResidualFilm> images;
        for (const View& view : views_)
            images.emplace_back(cloud.header(),
                                FilmSettings{size_, RenderMode::XRay, {}, brightness_},
                                coarseProjection(grid, cloud.header(), view.camera));
        const uint64_t unbiased = samplesForBothSigns(cloud.header());
        uint64_t done = 0, nextLevel = 4096;
        ProgressBar bar(transport);
        for (size_t c = 0; c < levels.samples.size(); ++c) {
            const uint64_t end = levels.samples[c];
            for (size_t v = 0; v < views_.size(); ++v)
                images[v].addSamples(cloud, done, end, views_[v].camera);
            done = end;
            bar.update(double(c + 1) / double(levels.samples.size()), formatCount(done));
            if (done < unbiased || (done < nextLevel && c + 1 < levels.samples.size())) continue;
            while (nextLevel <= done) nextLevel *= 2;
            std::vector<double> meanSquares;
            for (size_t v = 0; v < views_.size(); ++v)
                meanSquares.push_back(squared(rmsDifferenceGray(
                    images[v].intensity(), views_[v].reference, size_, brightness_)));
            addRows(transport, done, "K=" + std::to_string(factor), {levels.bytes[c]}, meanSquares);
        }
        bar.finish();
        fs::remove(file);
    }

    void volumes(double step) {
        const InMemoryVolume* source = &volume_;
        std::unique_ptr<InMemoryVolume> coarser;
        for (int factor = 1; factor <= 4; factor *= 2) {
            if (factor > 1) {
                coarser = halved(*source);
                source = coarser.get();
            }
            const uint64_t bytes = compressedBytes(*source);
            const ReconstructedDensity density(*source, KernelType::Tent);
            std::vector<double> meanSquares;
            for (const View& view : views_) {
                const auto image = rayCastImage(density, view.camera, {step});
                const std::vector<float> f(image.intensity.begin(), image.intensity.end());
                meanSquares.push_back(
                    squared(rmsDifferenceGray(f, view.reference, size_, brightness_)));
            }
            const std::string parameter = "1/" + std::to_string(factor) + " resolution";
            addRows("volume", 0, parameter, {bytes}, meanSquares);
            std::printf("%-16s %-16s %10llu bytes, ray cast RMS %.3f gray (%zu views)\n", "volume",
                        parameter.c_str(), (unsigned long long)bytes, pooledRms(meanSquares),
                        views_.size());
        }
    }

    const std::vector<Row>& rows() const { return rows_; }

  private:
    // Error of the point images at one level, and of the PNGs a server
    // would send instead (only once: the 16-bit and set-coded images differ
    // by the cells' rounding alone).
    void measureLevel(const std::string& transport, const std::vector<Film>& images, uint64_t bytes,
                      std::vector<uint64_t>& progressivePng, bool withPng) {
        const uint64_t samples = images.front().samples();
        std::vector<double> points, png;
        std::vector<uint64_t> pngSizes;
        for (size_t v = 0; v < views_.size(); ++v) {
            points.push_back(squared(
                rmsDifferenceGray(images[v].intensity(), views_[v].reference, size_, brightness_)));
            if (!withPng) continue;
            const std::vector<uint8_t> gray = images[v].pixels();
            png.push_back(squared(rmsDifferenceGray(dequantize(gray, scale_), views_[v].reference,
                                                    size_, brightness_)));
            pngSizes.push_back(pngBytes(gray, size_, out_ / "scratch.png"));
            progressivePng[v] += pngSizes.back();
        }
        addRows(transport, samples, "", {bytes}, points);
        if (!withPng) return;
        addRows("png", samples, "", pngSizes, png);
        addRows("png_progressive", samples, "", progressivePng, png);
    }

    // A row for the first view and one for all views. `bytes` holds one
    // figure for a transport whose bytes serve every view, else one per view.
    void addRows(const std::string& transport, uint64_t samples, const std::string& parameter,
                 const std::vector<uint64_t>& bytes, const std::vector<double>& meanSquares) {
        uint64_t all = 0;
        for (const uint64_t b : bytes) all += b;
        rows_.push_back(
            {transport, 1, samples, parameter, bytes.front(), std::sqrt(meanSquares.front())});
        if (views_.size() > 1)
            rows_.push_back(
                {transport, int(views_.size()), samples, parameter, all, pooledRms(meanSquares)});
    }

    static std::unique_ptr<InMemoryVolume> halved(const InMemoryVolume& v) {
        const VolumeInfo& in = v.info();
        VolumeInfo info = in;
        for (int a = 0; a < 3; ++a) info.dims[a] = (in.dims[a] + 1) / 2;
        info.spacing = in.spacing * 2.0;
        std::vector<float> out(size_t(info.voxelCount()));
        const auto& s = v.samples();
        auto at = [&](int64_t i, int64_t j, int64_t k) {
            i = std::min(i, in.dims[0] - 1), j = std::min(j, in.dims[1] - 1),
            k = std::min(k, in.dims[2] - 1);
            return double(s[size_t((k * in.dims[1] + j) * in.dims[0] + i)]);
        };
        for (int64_t k = 0; k < info.dims[2]; ++k)
            for (int64_t j = 0; j < info.dims[1]; ++j)
                for (int64_t i = 0; i < info.dims[0]; ++i) {
                    double sum = 0.0;
                    for (int d = 0; d < 8; ++d)
                        sum += at(2 * i + (d & 1), 2 * j + (d >> 1 & 1), 2 * k + (d >> 2));
                    out[size_t((k * info.dims[1] + j) * info.dims[0] + i)] = float(sum / 8.0);
                }
        return std::make_unique<InMemoryVolume>(info, std::move(out));
    }

    // The samples rounded to 8 bits (16 when the values need them), as a
    // volume viewer would download them, through zlib at gzip's default
    // level: higher levels save little on CT for several times the time,
    // which on a 1024^3 volume is tens of minutes.
    static uint64_t compressedBytes(const InMemoryVolume& v) {
        const auto& s = v.samples();
        const float top = *std::max_element(s.begin(), s.end());
        const int width = top > 255.5f ? 2 : 1;
        std::vector<uint8_t> raw(s.size() * size_t(width));
        for (size_t i = 0; i < s.size(); ++i) {
            const auto q = uint32_t(std::lround(std::clamp(s[i], 0.0f, 65535.0f)));
            raw[width * i] = uint8_t(q);
            if (width == 2) raw[2 * i + 1] = uint8_t(q >> 8);
        }
        uLongf length = compressBound(uLong(raw.size()));
        std::vector<uint8_t> packed(length);
        if (compress2(packed.data(), &length, raw.data(), uLong(raw.size()), 6) != Z_OK)
            throw Error("zlib could not compress the volume");
        return length;
    }

    InMemoryVolume& volume_;
    std::vector<View> views_;
    ImageSize size_;
    double brightness_, scale_;
    fs::path out_;
    std::vector<Row> rows_;
};

/// The tent reconstruction of `v` sampled `factor` times finer along each
/// axis, over the same world box: a large volume with the same content, to
/// show how the crossovers move with the voxel count.
std::unique_ptr<InMemoryVolume> upsampled(const InMemoryVolume& v, std::array<int, 3> factor) {
    const VolumeInfo& in = v.info();
    VolumeInfo info = in;
    for (int a = 0; a < 3; ++a) {
        info.dims[a] = in.dims[a] * factor[a];
        info.spacing[a] = in.spacing[a] / factor[a];
    }
    info.name = in.name + "_x" + std::to_string(factor[0]) + "x" + std::to_string(factor[1]) + "x" +
                std::to_string(factor[2]);
    // New voxel i sits at old index coordinate (i - (n' - 1) / 2) / F + (n - 1) / 2.
    auto taps = [&](int a, int64_t i, int64_t& i0, double& w1) {
        const double u =
            (double(i) - 0.5 * double(info.dims[a] - 1)) / factor[a] + 0.5 * double(in.dims[a] - 1);
        i0 = int64_t(std::floor(u));
        w1 = u - double(i0);
    };
    auto at = [&](int64_t i, int64_t j, int64_t k) {
        if (i < 0 || j < 0 || k < 0 || i >= in.dims[0] || j >= in.dims[1] || k >= in.dims[2])
            return 0.0;
        return double(v.at(i, j, k));
    };
    std::vector<float> out(size_t(info.voxelCount()));
    parallelFor(0, info.dims[2], 1, [&](int, int64_t kb, int64_t ke) {
        for (int64_t k = kb; k < ke; ++k) {
            int64_t k0;
            double wz;
            taps(2, k, k0, wz);
            for (int64_t j = 0; j < info.dims[1]; ++j) {
                int64_t j0;
                double wy;
                taps(1, j, j0, wy);
                float* row = &out[size_t((k * info.dims[1] + j) * info.dims[0])];
                for (int64_t i = 0; i < info.dims[0]; ++i) {
                    int64_t i0;
                    double wx;
                    taps(0, i, i0, wx);
                    double sum = 0.0;
                    for (int d = 0; d < 8; ++d) {
                        const int dx = d & 1, dy = d >> 1 & 1, dz = d >> 2;
                        sum += (dx ? wx : 1 - wx) * (dy ? wy : 1 - wy) * (dz ? wz : 1 - wz) *
                               at(i0 + dx, j0 + dy, k0 + dz);
                    }
                    row[i] = float(sum);
                }
            }
        }
    });
    return std::make_unique<InMemoryVolume>(info, std::move(out));
}

std::array<int, 3> upsampleOption(const ArgParser& args) {
    std::array<int, 3> f{1, 1, 1};
    if (!args.has("upsample")) return f;
    const std::string text = args.get("upsample");
    size_t at = 0;
    for (int a = 0; a < 3; ++a) {
        const size_t comma = text.find(',', at);
        const std::string part = text.substr(at, comma == std::string::npos ? comma : comma - at);
        f[a] = int(parseInteger(part, "--upsample", 1, 16));
        if (comma == std::string::npos) {
            if (a == 0)
                f[1] = f[2] = f[0];
            else if (a != 2)
                throw ArgumentError("--upsample takes F or FX,FY,FZ, not " + text);
            return f;
        }
        at = comma + 1;
    }
    throw ArgumentError("--upsample takes F or FX,FY,FZ, not " + text);
}

void writeCsv(const fs::path& path, const std::vector<Row>& rows) {
    const fs::path temp = path.string() + ".tmp";
    {
        std::ofstream out(temp);
        out << "transport,views,samples,parameter,bytes,rms_gray\n";
        for (const Row& r : rows)
            out << r.transport << ',' << r.views << ',' << r.samples << ',' << r.parameter << ','
                << r.bytes << ',' << r.rmsGray << '\n';
        if (!out) throw Error(temp.string() + ": could not write the results");
    }
    fs::rename(temp, path);
}

/// The orbit: `count` views evenly spaced in azimuth from `first`, at one
/// elevation; view 0 is the single-view case.
std::vector<View> orbitViews(const InMemoryVolume& volume, ImageSize size, ViewParams first,
                             int count) {
    std::vector<View> views;
    ProgressBar bar("reference");
    for (int i = 0; i < count; ++i) {
        ViewParams p = first;
        p.azimuthDeg = first.azimuthDeg + 360.0 * i / count;
        const Camera camera(volume.info(), p, size);
        views.push_back({camera, referenceImage(volume, KernelType::Tent, camera).intensity});
        bar.update(double(i + 1) / count, "view " + std::to_string(i + 1));
    }
    bar.finish();
    return views;
}

void addBytesEvalOptions(ArgParser& args) {
    args.positional("VOLUME", "a volume (see preprocess --help)");
    addViewOptions(args, "256x256", "30", "20");
    args.options({
        {"out", "DIR", "folder for bytes.csv and the chart"},
        {"samples", "N", "samples of the streamed clouds", "16M"},
        {"orbit", "N", "views of the orbit, evenly spaced in azimuth", "10"},
        {"step", "VOXELS", "ray-casting step of the volume transport", "0.5"},
        {"seed", "N", "random seed of the clouds", std::to_string(kDefaultSeed)},
        {"residual", "K", "coarse factor of the residual cloud (2, 4, 8; 0: none)", "2"},
        {"upsample", "F|FX,FY,FZ",
         "evaluate the tent upsampling of the volume, F times finer per axis (a large "
         "volume with the same content)"},
    });
    addBrightnessOption(args);
    args.flag("no-plot", "do not draw the chart");
    addVolumeOptions(args);
}

// The rows of the streamed clouds: 16-bit and float32 positions, and
// set-coded at a quarter of a pixel.
void measureClouds(const ArgParser& args, const VolumeInfo& info, ImageSize size,
                   BytesEvaluation& evaluation) {
    PreprocessOptions options;
    options.samples = parseCount(args.get("samples"), "--samples");
    options.seed = uint64_t(parseInteger(args.get("seed"), "--seed", 0, INT64_MAX));
    evaluation.points("points16", options);
    // What a cloud made with no image in mind holds: float32 positions.
    options.positions = PositionEncoding::Float32;
    evaluation.points("points_float32", options);
    options.positions = PositionEncoding::UNorm16;
    options.coding = ChunkCoding::Set;
    // Positions only as fine as the images resolve: a quarter of a pixel.
    options.precision = precisionForImages(info, {size.width, size.height, 1.0});
    options.chunkSchedule = {4096, 8192, 16384, 32768};
    evaluation.points("points_set", options);
    const int factor = int(parseInteger(args.get("residual"), "--residual", 0, 8));
    if (factor == 0) return;
    if (factor != 2 && factor != 4 && factor != 8)
        throw ArgumentError("--residual: " + args.get("residual") + " is not 2, 4, 8 or 0");
    // As the server's stream clouds: chunks up to 16K, so that the signs mix early.
    options.chunkSchedule = {4096, 8192};
    options.chunkSamples = 16384;
    evaluation.residual(factor, options);
}

}  // namespace

int runEvalBytes(int argc, char** argv) {
    ArgParser args(
        "mcvr-server eval-bytes VOLUME --out DIR [options]",
        "Measures the RMS error (gray levels of Eq. 15, against the exact image) of what a remote\n"
        "viewer has after receiving each number of bytes: a point cloud streamed whole chunk by\n"
        "whole chunk (16-bit and float32 positions, set-coded at a quarter of a pixel, and a\n"
        "set-coded residual cloud of --residual K after its coarse grid), the\n"
        "volume compressed with zlib and ray cast by the client (full, half and quarter\n"
        "resolution), and 8-bit PNG images rendered by the server (one per view and sample\n"
        "count, or every doubling of a progressive stream). Rows for the first view and for an\n"
        "orbit of --orbit views go to DIR/bytes.csv; bench/plot_bytes.py draws\n"
        "DIR/bytes_vs_error.png from it.");
    addBytesEvalOptions(args);
    if (!args.parse(argc, argv)) return 0;
    if (!args.has("out")) throw ArgumentError("--out DIR is required");

    const fs::path out = args.get("out");
    fs::create_directories(out);
    const ImageSize size = sizeOption(args);
    const double brightness = brightnessOption(args);
    const ViewParams first = viewOptions(args);
    const int orbit = int(parseInteger(args.get("orbit"), "--orbit", 1, 360));
    auto volume = readAll(*openVolume(args.positionalValue(0), volumeOptions(args)));
    if (const auto factor = upsampleOption(args); factor != std::array<int, 3>{1, 1, 1})
        volume = upsampled(*volume, factor);
    const VolumeInfo& info = volume->info();
    std::printf("volume       %s %lldx%lldx%lld, %.0f MB of float samples\n", info.name.c_str(),
                (long long)info.dims[0], (long long)info.dims[1], (long long)info.dims[2],
                double(info.voxelCount()) * 4e-6);

    BytesEvaluation evaluation(*volume, orbitViews(*volume, size, first, orbit), size, brightness,
                               out);
    measureClouds(args, info, size, evaluation);
    evaluation.volumes(parseNumber(args.get("step"), "--step"));

    const fs::path csv = out / "bytes.csv";
    writeCsv(csv, evaluation.rows());
    fs::remove(out / "scratch.png");
    std::printf("wrote %s (%zu rows)\n", csv.string().c_str(), evaluation.rows().size());
    if (!args.has("no-plot")) drawCharts("plot_bytes.py", csv);
    return 0;
}

}  // namespace mcvr
