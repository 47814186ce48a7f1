#pragma once
// Shared steps of the stability suite: sample a small synthetic volume with
// the real preprocessor, render it with the real accumulator, compare the
// image with a reference, and print each measured figure on a line of its
// own ("[stability] ...") so that the README can quote what the tests saw.

#include <cmath>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/image/image_metrics.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/sampling/preprocess.h"
#include "core/volume/slab_source.h"
#include "tests/support/test_volumes.h"

namespace mcvr::test {

/// One measured figure, printed so that it stands out in the test log.
template <typename... Args>
void report(const char* format, Args... args) {
    std::printf("[stability] ");
    std::printf(format, args...);
    std::printf("\n");
    std::fflush(stdout);
}

/// A smooth blob over a faint background, 24^3 voxels.
inline std::unique_ptr<InMemoryVolume> smoothBlob() {
    return makeVolume(24, 24, 24, [](int64_t i, int64_t j, int64_t k) {
        const double r2 =
            (i - 11.5) * (i - 11.5) + (j - 12.0) * (j - 12.0) + (k - 11.0) * (k - 11.0);
        return float(std::exp(-r2 / 40.0) + 0.05);
    });
}

/// A uniform 32^3 cube: seen along z its projection is flat wherever the
/// tent's edges do not reach, so a deep zoom into its middle is a uniform image.
inline std::unique_ptr<InMemoryVolume> uniformCube() {
    return makeVolume(32, 32, 32, [](int64_t, int64_t, int64_t) { return 1.0f; });
}

inline PointCloud sampleCloud(InMemoryVolume& volume, uint64_t samples, uint64_t seed,
                              SamplingMethod method = SamplingMethod::MonteCarlo,
                              KernelType kernel = KernelType::Tent) {
    PreprocessOptions options;
    options.samples = samples;
    options.seed = seed;
    options.method = method;
    options.kernel = kernel;
    volume.rewind();
    return preprocess(volume, options);
}

inline Camera axisCamera(const VolumeInfo& volume, ImageSize size, double azimuth = 0.0,
                         double elevation = 0.0, double zoom = 1.0) {
    ViewParams view;
    view.azimuthDeg = azimuth;
    view.elevationDeg = elevation;
    view.zoom = zoom;
    return Camera(volume, view, size);
}

inline Accumulator renderCloud(const PointCloud& cloud, const Camera& camera) {
    Accumulator acc(camera.size());
    acc.add(cloud.header(), cloud.positions(), camera);
    return acc;
}

/// A Monte Carlo image against its reference: the measured RMS error, the
/// one Eq. 13 predicts, the image's own estimate, the z statistics.
struct Comparison {
    double rmsGray = 0;        ///< measured against the reference
    double predictedGray = 0;  ///< sqrt(mean p (1 - p) / M) L W H B from the reference
    double estimatedGray = 0;  ///< sqrt(mean I (1 - I) / M) L W H B from the image
    double meanSquareZ = 0;    ///< mean z^2 over pixels expecting >= 10 samples
    double meanZ = 0;          ///< mean z over the same pixels
    size_t occupied = 0;       ///< how many pixels that is
    double within4 = 0;        ///< share of all pixels with |z| <= 4
    /// Standard deviations, from the reference, of rmsGray / predictedGray
    /// and of meanSquareZ, for counts that are Poisson with mean M p:
    /// Var (X - l)^2 = l + 2 l^2 and Var z^2 = 2 + 1 / l.
    double rmsRatioSd = 0;
    double meanSquareZSd = 0;
};

Comparison compareWithReference(const Accumulator& acc, std::span<const double> reference,
                                double brightness = kDefaultBrightness);

/// Same as compareWithReference restricted to the pixels `keep` selects.
Comparison compareWithReference(const Accumulator& acc, std::span<const double> reference,
                                const std::vector<bool>& keep,
                                double brightness = kDefaultBrightness);

/// Runs a command (argv[0] = its name) and returns what it printed.
struct CommandOutput {
    int status = -1;
    std::string out, err;
};
CommandOutput runCommand(int (*command)(int, char**), std::vector<std::string> words);

/// Writes `volume` as a float NRRD file with an attached header.
void writeNrrd(const std::string& path, const InMemoryVolume& volume);

}  // namespace mcvr::test
