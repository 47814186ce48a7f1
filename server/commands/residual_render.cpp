#include "server/commands/residual_render.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli/command_options.h"
#include "cli/shading_options.h"
#include "core/cloud/cloud_reader.h"
#include "core/image/image_io.h"
#include "core/image/image_quantization.h"
#include "core/render/coarse_projection.h"
#include "core/render/residual_film.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "protocol/stop_rule.h"

namespace mcvr {

uint64_t residualSamplesForOneGrayLevel(const CloudHeader& header, ImageSize size,
                                        double brightness) {
    // The stream's stop rule and the server's images take the same count.
    return protocol::sampleBudget(
        protocol::TargetErrorStop{1.0, size.width, size.height, brightness}, header);
}

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

uint64_t residualPrefix(const ArgParser& args, const CloudHeader& header, ImageSize size,
                        double brightness) {
    if (auto prefix = args.find("prefix")) return parseCount(*prefix, "--prefix");
    if (auto samples = args.find("samples"))
        return *samples == "auto" ? residualSamplesForOneGrayLevel(header, size, brightness)
                                  : parseCount(*samples, "--samples");
    return kAllSamples;
}

void checkResidualOptions(const ArgParser& args, const std::string& input) {
    if (shadingOptions(args).mode != RenderMode::XRay)
        throw ArgumentError(input +
                            " is a residual cloud, which makes X-ray images only: its "
                            "coarse part would need the shading or depth-cue weights applied "
                            "exactly; render a plain cloud of the volume for --mode " +
                            args.get("mode"));
    if (args.has("progressive"))
        throw ArgumentError("--progressive takes plain clouds; " + input + " is a residual cloud");
}

}  // namespace

int renderResidual(const ArgParser& args) {
    const std::string input = args.positionalValue(0);
    checkResidualOptions(args, input);
    const ImageSize size = sizeOption(args);
    const double brightness = brightnessOption(args);
    const auto loadStart = Clock::now();
    CloudReader reader{std::filesystem::path(input)};
    const CloudHeader header = reader.header();
    std::string warning;
    const PointCloud cloud =
        readCloud(reader, residualPrefix(args, header, size, brightness), &warning);
    if (!warning.empty()) std::fprintf(stderr, "warning: %s\n", warning.c_str());
    const double loadSeconds = secondsSince(loadStart);

    const Camera camera(header.volume, viewOptions(args), size);
    const auto coarseStart = Clock::now();
    std::vector<double> coarse = coarseProjection(*reader.coarse(), header, camera);
    const double coarseSeconds = secondsSince(coarseStart);
    FilmSettings settings;
    settings.size = size;
    settings.brightness = brightness;
    ResidualFilm film(header, settings, std::move(coarse));
    const auto renderStart = Clock::now();
    film.addSamples(cloud, 0, cloud.size(), camera);
    const double renderSeconds = secondsSince(renderStart);

    const std::string png = args.get("output");
    writeImage8(png, film.pixels(), size);
    if (auto exr = args.find("float")) writeImageFloat(*exr, film.intensity(), size);
    const ResidualFields& r = *header.residual;
    std::printf("image        %s (%s)\n", png.c_str(), toString(size).c_str());
    std::printf("residual     K = %d, D/F = %.3f\n", r.factor, r.residualMass() / r.densityMass);
    std::printf("samples      %llu (one gray level at B = %g asks %llu)\n",
                (unsigned long long)cloud.size(), brightness,
                (unsigned long long)residualSamplesForOneGrayLevel(header, size, brightness));
    std::printf("rms error    %.3f gray levels (estimated)\n", film.estimatedRmsGray());
    std::printf("load         %.3f s\n", loadSeconds);
    std::printf("coarse image %.3f s\n", coarseSeconds);
    std::printf("render       %.3f s\n", renderSeconds);
    return 0;
}

}  // namespace mcvr
