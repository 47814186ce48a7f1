#include "tests/stability/stability_support.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "core/image/image_quantization.h"

namespace mcvr::test {

Comparison compareWithReference(const Accumulator& acc, std::span<const double> reference,
                                double brightness) {
    return compareWithReference(acc, reference, std::vector<bool>(reference.size(), true),
                                brightness);
}

Comparison compareWithReference(const Accumulator& acc, std::span<const double> reference,
                                const std::vector<bool>& keep, double brightness) {
    const std::vector<float> image = acc.intensity();
    std::vector<float> kept;
    std::vector<double> keptReference;
    for (size_t i = 0; i < image.size(); ++i)
        if (keep[i]) {
            kept.push_back(image[i]);
            keptReference.push_back(reference[i]);
        }
    // The metrics take W * H images; a selection is a 1 x n image with the
    // gray scale of the full one, so that brightness keeps its meaning.
    const ImageSize size = acc.size();
    const ImageSize line{int(kept.size()), 1};
    const double rescale = double(size.pixels()) / double(line.pixels());
    const uint64_t m = acc.total();
    Comparison c;
    c.rmsGray = rmsDifferenceGray(kept, keptReference, line, brightness * rescale);
    c.predictedGray = predictedRmsGray(keptReference, line, m, brightness * rescale);
    double estimate = 0;
    for (float i : kept) estimate += double(i) * (1.0 - double(i));
    c.estimatedGray =
        std::sqrt(estimate / double(kept.size()) / double(m)) * grayScale(size, brightness);
    const std::vector<double> z = zScores(kept, keptReference, m);
    double sum = 0, sumSquares = 0, meanCounts = 0, squaredErrorVariance = 0, zSquareVariance = 0;
    for (size_t i = 0; i < z.size(); ++i) {
        const double l = keptReference[i] * double(m);
        meanCounts += l;
        squaredErrorVariance += l + 2 * l * l;
        if (l < 10) continue;
        sum += z[i];
        sumSquares += z[i] * z[i];
        zSquareVariance += 2 + 1 / l;
        ++c.occupied;
    }
    // The mean squared error has relative sd sqrt(sum Var) / sum l; its
    // root has half that.
    if (meanCounts > 0) c.rmsRatioSd = 0.5 * std::sqrt(squaredErrorVariance) / meanCounts;
    if (c.occupied > 0) {
        c.meanZ = sum / double(c.occupied);
        c.meanSquareZ = sumSquares / double(c.occupied);
        c.meanSquareZSd = std::sqrt(zSquareVariance) / double(c.occupied);
    }
    c.within4 = fractionWithin(z, 4.0);
    return c;
}

CommandOutput runCommand(int (*command)(int, char**), std::vector<std::string> words) {
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    CommandOutput r;
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    try {
        r.status = command(int(argv.size()), argv.data());
    } catch (...) {
        r.out = testing::internal::GetCapturedStdout();
        r.err = testing::internal::GetCapturedStderr();
        throw;
    }
    r.out = testing::internal::GetCapturedStdout();
    r.err = testing::internal::GetCapturedStderr();
    return r;
}

void writeNrrd(const std::string& path, const InMemoryVolume& volume) {
    const VolumeInfo& info = volume.info();
    std::ofstream out(path, std::ios::binary);
    out << "NRRD0004\ntype: float\ndimension: 3\nsizes: " << info.dims[0] << ' ' << info.dims[1]
        << ' ' << info.dims[2] << "\nspacings: " << info.spacing.x << ' ' << info.spacing.y << ' '
        << info.spacing.z << "\nendian: little\nencoding: raw\n\n";
    const auto samples = volume.samples();
    out.write(reinterpret_cast<const char*>(samples.data()),
              std::streamsize(samples.size() * sizeof(float)));
    if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace mcvr::test
