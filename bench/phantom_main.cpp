// mcvr-phantom: the large-volume benchmark's test volume and its exact image.
//
//   mcvr-phantom write OUT.nhdr --size N [--type uint16|float32] [--seed S]
//       an N^3 ball phantom (core/reference/ball_phantom.h) as a detached
//       NRRD (OUT.nhdr, OUT.raw) and its description (OUT.json), written slab
//       by slab, never whole in memory: uint16 densities, or a signed float32
//       field that a density window maps back to them
//   mcvr-phantom image OUT.json -o EXACT.exr [view options] [--compare IMAGE.exr]
//       the exact orthographic image I_uv; with --compare, the RMS difference
//       of IMAGE.exr from it in gray levels, as one JSON line

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/command_options.h"
#include "core/image/image_io.h"
#include "core/image/image_metrics.h"
#include "core/reference/ball_phantom.h"
#include "core/util/arg_parser.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/parse.h"
#include "core/util/progress_bar.h"
#include "core/util/text_file.h"

namespace mcvr {
namespace {
namespace fs = std::filesystem;

constexpr double kMaxUInt16 = 65535.0;
constexpr int64_t kSlabSlices = 4;

/// How the phantom's densities d are stored: rounded to uint16, or as a
/// signed float32 field v = d - 0.5 (d at most 0.8, so v in [-0.5, 0.3]),
/// a simulation field that only the density window [-0.5, 0.5] maps back to
/// d.
struct StoredField {
    ScalarType type = ScalarType::UInt16;
    double maxDensity = kMaxUInt16;
    double offset = 0.0;
    std::array<double, 2> window{};  ///< the density window that gives d; none for uint16

    static StoredField forType(const std::string& name) {
        if (name == "uint16") return {};
        if (name == "float32") return {ScalarType::Float32, 1.0, 0.5, {-0.5, 0.5}};
        throw ArgumentError("--type: '" + name + "' is not uint16 or float32");
    }
    size_t bytes() const { return type == ScalarType::UInt16 ? 2 : 4; }
    const char* nrrdType() const { return type == ScalarType::UInt16 ? "uint16" : "float"; }
};

/// The slab's samples as the field stores them, little-endian bytes; throws
/// when one does not fit in uint16.
void encodeSlab(const std::vector<float>& slab, const StoredField& field, std::vector<char>& out,
                const fs::path& raw) {
    out.resize(slab.size() * field.bytes());
    for (size_t i = 0; i < slab.size(); ++i) {
        if (field.type == ScalarType::Float32) {
            const float v = float(double(slab[i]) - field.offset);
            std::memcpy(out.data() + 4 * i, &v, 4);
            continue;
        }
        const double v = std::round(double(slab[i]));
        if (!(v >= 0 && v <= kMaxUInt16))
            throw ArgumentError(raw.string() + ": a sample of the phantom (" + std::to_string(v) +
                                ") does not fit in uint16; choose another --seed");
        const uint16_t q = uint16_t(v);
        std::memcpy(out.data() + 2 * i, &q, 2);
    }
}

/// Writes the samples slab by slab to a temporary file beside `raw`, synced
/// and renamed into place, so that a reader never sees a partial volume.
void writeRaw(const BallPhantom& phantom, const VolumeInfo& info, const StoredField& field,
              const fs::path& raw) {
    const fs::path temp = temporaryBeside(raw);
    std::FILE* file = std::fopen(temp.c_str(), "wb");
    if (!file) throw Error(raw.string() + ": cannot create the file (is the folder writable?)");
    const int64_t n = info.dims[2], slice = info.sliceVoxels();
    std::vector<float> slab;
    std::vector<char> bytes;
    ProgressBar progress("phantom");
    bool ok = true;
    for (int64_t z0 = 0; z0 < n && ok; z0 += kSlabSlices) {
        const int64_t count = std::min(kSlabSlices, n - z0);
        slab.assign(size_t(count * slice), 0.0f);
        parallelFor(0, count, 1, [&](int, int64_t b, int64_t e) {
            for (int64_t z = b; z < e; ++z)
                phantom.sampleSlice(
                    info, z0 + z, std::span<float>(slab).subspan(size_t(z * slice), size_t(slice)));
        });
        encodeSlab(slab, field, bytes, raw);
        ok = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
        progress.update(double(z0 + count) / double(n));
    }
    progress.finish();
    ok = ok && std::fflush(file) == 0 && ::fsync(fileno(file)) == 0;
    ok = std::fclose(file) == 0 && ok;
    std::error_code ec;
    if (ok) fs::rename(temp, raw, ec);
    if (!ok || ec) {
        fs::remove(temp, ec);
        throw Error(raw.string() + ": cannot write the samples (is the disk full?)");
    }
}

std::string nrrdHeader(const VolumeInfo& info, const StoredField& field, const fs::path& raw) {
    const std::string n = std::to_string(info.dims[0]);
    return "NRRD0004\ntype: " + std::string(field.nrrdType()) + "\ndimension: 3\nsizes: " + n +
           " " + n + " " + n + "\nspacings: 1 1 1\nendian: little\nencoding: raw\ndata file: " +
           raw.filename().string() + "\n";
}

int runWrite(int argc, char** argv) {
    ArgParser args("mcvr-phantom write OUT.nhdr --size N [--type uint16|float32] [--seed S]",
                   "Writes an N^3 ball phantom as OUT.nhdr + OUT.raw and its description "
                   "OUT.json: uint16 densities, or a signed float32 field (density - 0.5) "
                   "that the density window -0.5,0.5 maps back to the densities (the "
                   "description's \"window\").");
    args.positional("OUT", "the NRRD header to write (.nhdr)");
    args.option("size", "N", "voxels along each axis", "256");
    args.option("type", "uint16|float32", "how the samples are stored", "uint16");
    args.option("seed", "S", "where the lumps and holes lie", "20030101");
    if (!args.parse(argc, argv, 2)) return 0;
    const fs::path out = args.positionalValue(0);
    const int64_t n = parseInteger(args.get("size"), "--size", 8, 1 << 16);
    const StoredField field = StoredField::forType(args.get("type"));
    VolumeInfo info;
    info.dims = {n, n, n};
    info.type = field.type;
    const BallPhantom phantom = BallPhantom::textured(
        n, uint64_t(parseInteger(args.get("seed"), "--seed", 0, INT64_MAX)), field.maxDensity);
    const fs::path raw = fs::path(out).replace_extension(".raw");
    writeRaw(phantom, info, field, raw);
    writeTextFile(out, nrrdHeader(info, field, raw));
    nlohmann::json description = phantom.toJson();
    description["dims"] = {n, n, n};
    description["spacing"] = {1.0, 1.0, 1.0};
    if (field.type == ScalarType::Float32) description["window"] = field.window;
    writeTextFile(fs::path(out).replace_extension(".json"), description.dump(1) + "\n");
    std::printf("%s: %lld^3 %s, %.2f GiB\n", out.c_str(), static_cast<long long>(n),
                args.get("type").c_str(),
                double(info.voxelCount()) * double(field.bytes()) / double(1ll << 30));
    return 0;
}

VolumeInfo describedVolume(const nlohmann::json& json, const std::string& path) {
    if (!json.contains("dims") || !json["dims"].is_array() || json["dims"].size() != 3 ||
        !json.contains("spacing") || !json["spacing"].is_array() || json["spacing"].size() != 3)
        throw ArgumentError(path + ": expected \"dims\" and \"spacing\" arrays of three numbers");
    VolumeInfo info;
    for (int a = 0; a < 3; ++a) {
        info.dims[size_t(a)] = json["dims"][size_t(a)].get<int64_t>();
        info.spacing[a] = json["spacing"][size_t(a)].get<double>();
    }
    return info;
}

int runImage(int argc, char** argv) {
    ArgParser args("mcvr-phantom image PHANTOM.json -o EXACT.exr [options]",
                   "Writes the exact orthographic image of a phantom written by `write`.");
    args.positional("PHANTOM", "the description written beside the volume (.json)");
    args.option("output", "EXACT.exr", "the exact normalized image, one-channel float");
    args.alias('o', "output");
    args.option("compare", "IMAGE.exr",
                "print the RMS difference of this image from the exact one");
    addViewOptions(args);
    addBrightnessOption(args);
    if (!args.parse(argc, argv, 2)) return 0;
    const std::string path = args.positionalValue(0);
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open the phantom's description");
    const nlohmann::json json = nlohmann::json::parse(in, nullptr, false);
    if (json.is_discarded()) throw ArgumentError(path + ": not JSON");
    const Camera camera(describedVolume(json, path), viewOptions(args), sizeOption(args));
    const std::vector<double> exact = BallPhantom::fromJson(json).image(camera);
    if (args.has("output"))
        writeImageFloat(args.get("output"), std::vector<float>(exact.begin(), exact.end()),
                        camera.size());
    if (auto compare = args.find("compare")) {
        const ImageData<float> image = readImageFloat(*compare);
        if (image.channels != 1 || image.size().width != camera.size().width ||
            image.size().height != camera.size().height)
            throw ArgumentError(*compare +
                                ": expected a one-channel float image of the view's size");
        const double b = brightnessOption(args);
        std::printf("{\"rms_gray\":%.6g,\"bias_gray\":%.6g}\n",
                    rmsDifferenceGray(image.data, exact, camera.size(), b),
                    meanBiasGray(image.data, exact, camera.size(), b));
    }
    return 0;
}

}  // namespace
}  // namespace mcvr

int main(int argc, char** argv) {
    const std::string command = argc > 1 ? argv[1] : "";
    try {
        if (command == "write") return mcvr::runWrite(argc, argv);
        if (command == "image") return mcvr::runImage(argc, argv);
        std::fprintf(stderr,
                     "usage: mcvr-phantom write|image ... (COMMAND --help for its options)\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mcvr-phantom %s: %s\n", command.c_str(), e.what());
        return 2;
    }
}
