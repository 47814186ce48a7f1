// What set coding does to images, against the exact reference
// (CONVENTIONS.md, exactAxisImage):
//  - the cells add an error below a tenth of the Monte Carlo error at the
//    Eq. 17 sample count, for the precision derived from the image size;
//  - a prefix that ends inside a chunk stays unbiased (per-pixel z-scores),
//    while the same prefix taken in curve order would not be;
//  - set-coded files read back have the error Monte Carlo theory predicts.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include <unistd.h>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/cloud/image_target.h"
#include "core/image/image_metrics.h"
#include "core/reference/axis_projection.h"
#include "core/render/accumulator.h"
#include "core/sampling/kernel.h"
#include "core/sampling/preprocess.h"
#include "core/volume_io/open_volume.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

// The core accuracy tests' volume: 24 x 20 x 16, anisotropic, with empty
// voxels and an empty slice.
std::unique_ptr<InMemoryVolume> testVolume() {
    return test::makeLumpyVolume(24, 20, 16, 17, glm::dvec3(1.0, 1.5, 2.5));
}

// The exact image of the density set coding decodes to: each cell of p
// voxels (from the support's lo) holds the mass the reconstruction puts in
// it, spread uniformly. Seen along volume axis `viewAxis`, that is a box-kernel
// volume of cells in the two other axes and one cell deep.
std::vector<double> cellReference(const InMemoryVolume& volume, KernelType kernel, double p,
                                  int viewAxis, const Camera& camera) {
    const VolumeInfo& info = volume.info();
    const double r = kernelRadius(kernel);
    const int u = viewAxis == 0 ? 1 : 0, v = viewAxis == 2 ? 1 : 2;
    // Per axis: weights[c][i] = the share of voxel i's kernel inside cell c.
    auto weights = [&](int axis, int64_t& cells) {
        const double extent = double(info.dims[size_t(axis)]) - 1.0 + 2.0 * r;
        cells = int64_t(std::llround(extent / p));
        EXPECT_NEAR(double(cells) * p, extent, 1e-9) << "cells must tile the support";
        std::vector<double> w(size_t(cells * info.dims[size_t(axis)]));
        for (int64_t c = 0; c < cells; ++c)
            for (int64_t i = 0; i < info.dims[size_t(axis)]; ++i) {
                const double a = -r + double(c) * p - double(i), b = a + p;
                w[size_t(c * info.dims[size_t(axis)] + i)] =
                    kernelCdf(kernel, b) - kernelCdf(kernel, a);
            }
        return w;
    };
    int64_t nu = 0, nv = 0;
    const std::vector<double> wu = weights(u, nu), wv = weights(v, nv);
    const int64_t du = info.dims[size_t(u)], dv = info.dims[size_t(v)];
    std::vector<double> projected(size_t(du * dv), 0.0);
    for (int64_t k = 0; k < info.dims[2]; ++k)
        for (int64_t j = 0; j < info.dims[1]; ++j)
            for (int64_t i = 0; i < info.dims[0]; ++i) {
                const int64_t idx[3] = {i, j, k};
                projected[size_t(idx[v] * du + idx[u])] += volume.at(i, j, k);
            }
    // Cell masses M = Wv P Wu^T, stored as the samples of the cell volume.
    std::vector<double> half(size_t(dv * nu), 0.0);
    for (int64_t b = 0; b < dv; ++b)
        for (int64_t c = 0; c < nu; ++c)
            for (int64_t a = 0; a < du; ++a)
                half[size_t(b * nu + c)] += projected[size_t(b * du + a)] * wu[size_t(c * du + a)];
    VolumeInfo cellInfo = info;
    cellInfo.dims[size_t(u)] = nu;
    cellInfo.dims[size_t(v)] = nv;
    cellInfo.dims[size_t(viewAxis)] = 1;
    cellInfo.spacing[u] = p * info.spacing[u];
    cellInfo.spacing[v] = p * info.spacing[v];
    std::vector<float> masses(size_t(nu * nv));
    for (int64_t d = 0; d < nv; ++d)
        for (int64_t c = 0; c < nu; ++c) {
            double m = 0;
            for (int64_t b = 0; b < dv; ++b) m += wv[size_t(d * dv + b)] * half[size_t(b * nu + c)];
            // The cell volume's x is axis u and its y axis v in volume order.
            masses[size_t(d * nu + c)] = float(m);
        }
    return exactAxisImage(InMemoryVolume(cellInfo, std::move(masses)), KernelType::Box, camera);
}

struct View {
    double azimuth, elevation;
    int axis;  // the volume axis the view looks along
};
const View kViews[] = {{0, 0, 2}, {90, 0, 0}, {0, 90, 1}};

ViewParams viewParams(const View& v, double zoom = 1.0) {
    ViewParams p;
    p.azimuthDeg = v.azimuth;
    p.elevationDeg = v.elevation;
    p.zoom = zoom;
    return p;
}

// RMS gray levels the cells add, over the Monte Carlo error at Eq. 17's count.
double quantizationShare(const InMemoryVolume& volume, KernelType kernel, ImageSize size,
                         double zoom, const View& view, double* precisionUsed) {
    const double p = precisionForImages(volume.info(), {size.width, size.height, zoom});
    *precisionUsed = p;
    const Camera camera(volume.info(), viewParams(view, zoom), size);
    const std::vector<double> exact = exactAxisImage(volume, kernel, camera);
    const std::vector<double> cells = cellReference(volume, kernel, p, view.axis, camera);
    const std::vector<float> cellImage(cells.begin(), cells.end());
    const double added = rmsDifferenceGray(cellImage, exact, size);
    return added / predictedRmsGray(exact, size, samplesForOneGrayLevel(size));
}

TEST(SetAccuracy, CellsAddLessThanATenthOfTheMonteCarloError) {
    auto volume = testVolume();
    for (KernelType k : {KernelType::Tent, KernelType::Box})
        for (ImageSize size : {ImageSize{48, 40}, ImageSize{128, 96}})
            for (double zoom : {1.0, 2.0})
                for (const View& view : kViews) {
                    double p = 0;
                    const double share = quantizationShare(*volume, k, size, zoom, view, &p);
                    std::printf(
                        "%s %dx%d zoom %g along %d: precision %g, cells add %.4f of "
                        "the Eq. 17 Monte Carlo error\n",
                        kernelName(k).c_str(), size.width, size.height, zoom, view.axis, p, share);
                    EXPECT_LT(share, 0.1) << kernelName(k) << " " << toString(size) << " zoom "
                                          << zoom << " axis " << view.axis << " p " << p;
                }
}

TEST(SetAccuracy, CellsAddLessThanATenthOfTheMonteCarloErrorOnARealCt) {
    const auto file = std::filesystem::path(MCVR_SHARED_DATA) / "headsq.nhdr";
    if (!std::filesystem::exists(file)) GTEST_SKIP() << "no shared data at " << file;
    auto source = openVolume(file);
    const auto volume = readAll(*source);
    for (ImageSize size : {ImageSize{128, 128}, ImageSize{256, 256}})
        for (const View& view : kViews) {
            double p = 0;
            const double share = quantizationShare(*volume, KernelType::Tent, size, 1.0, view, &p);
            std::printf("headsq %dx%d along %d: precision %g, cells add %.4f\n", size.width,
                        size.height, view.axis, p, share);
            EXPECT_LT(share, 0.1) << toString(size) << " axis " << view.axis;
        }
}

// The reference above is what decoded clouds follow: with cells larger
// than pixels, a set-coded image matches it and not the exact image.
TEST(SetAccuracy, DecodedCloudsFollowTheCellReference) {
    // 23 x 19 x 15 voxels: the tent support, 24 x 20 x 16, tiles into cells of 2.
    auto lumpy = test::makeLumpyVolume(23, 19, 15, 17);
    VolumeInfo info = lumpy->info();
    info.spacing = glm::dvec3(1.0, 1.5, 2.5);
    auto volume = std::make_unique<InMemoryVolume>(
        info, std::vector<float>(lumpy->samples().begin(), lumpy->samples().end()));
    // At a million samples the noise hides the 256 jitter slices of a cell
    // (a slice here is 1/20 pixel; at the precisions used, 1/1000).
    PreprocessOptions o;
    o.samples = 1000000;
    o.coding = ChunkCoding::Set;
    o.precision = 2.0;
    const PointCloud cloud = preprocess(*volume, o);
    const ImageSize size{48, 40};
    const Camera camera(volume->info(), ViewParams{}, size);
    Accumulator acc(size);
    acc.add(cloud.header(), cloud.positions(), camera);
    const std::vector<float> image = acc.intensity();
    const auto cells = cellReference(*volume, KernelType::Tent, 2.0, 2, camera);
    const auto exact = exactAxisImage(*volume, KernelType::Tent, camera);
    EXPECT_GT(fractionWithin(zScores(image, cells, cloud.size()), 3.0), 0.99);
    EXPECT_NEAR(rmsDifferenceGray(image, cells, size) / predictedRmsGray(cells, size, cloud.size()),
                1.0, 0.1);
    EXPECT_LT(fractionWithin(zScores(image, exact, cloud.size()), 3.0), 0.9);
}

struct Measured {
    double ratio = 0, passFraction = 0;
};

Measured measure(const InMemoryVolume& volume, const PositionBlock& positions,
                 const CloudHeader& header, uint64_t samples) {
    const ImageSize size{48, 40};
    const Camera camera(volume.info(), ViewParams{}, size);
    Accumulator acc(size);
    acc.add(header, positions, camera);
    const std::vector<double> exact = exactAxisImage(volume, header.kernel, camera);
    const std::vector<float> image = acc.intensity();
    return {rmsDifferenceGray(image, exact, size) / predictedRmsGray(exact, size, samples),
            fractionWithin(zScores(image, exact, samples), 3.0)};
}

// A set-coded cloud at the precision the test images (48 x 40) need.
PointCloud setCloud(InMemoryVolume& volume, uint64_t samples, const std::string& schedule) {
    PreprocessOptions o;
    o.samples = samples;
    o.coding = ChunkCoding::Set;
    o.precision = precisionForImages(volume.info(), {48, 40, 1.0});
    const ChunkSizes sizes = ChunkSizes::parse(schedule, "schedule");
    o.chunkSchedule = sizes.schedule;
    o.chunkSamples = sizes.chunkSamples;
    return preprocess(volume, o);
}

TEST(SetAccuracy, PrefixesThatEndInsideAChunkAreUnbiased) {
    auto volume = testVolume();
    const PointCloud cloud = setCloud(*volume, 1000000, "4K..256K");
    std::stringstream file;
    writeCloud(file, cloud);
    const CloudHeader& h = cloud.header();
    // A third of the way into the chunk that holds sample 300000: a prefix
    // of about the Eq. 17 count of the image (491520 samples).
    const uint64_t c = chunkOfSample(h, 300000);
    const uint64_t m = firstSampleOfChunk(h, c) + chunkSampleCount(h, c) / 3;
    ASSERT_EQ(chunkSampleCount(h, c), 1u << 18);
    const PointCloud prefix = readCloud(file, m);
    ASSERT_EQ(prefix.size(), m);
    const Measured good = measure(*volume, prefix.positions(), h, m);
    EXPECT_NEAR(good.ratio, 1.0, 0.1);
    EXPECT_GT(good.passFraction, 0.99);

    // The test has the power to see a biased subset: the same prefix with
    // its last chunk cut in curve order instead.
    file.clear();
    file.seekg(0);
    CloudReader reader(file);
    PointCloud curve(h);
    curve.resize(0);
    DecodedChunk chunk;
    while (curve.size() < m && reader.next(chunk)) {
        const uint64_t take = std::min<uint64_t>(chunk.count, m - curve.size());
        const uint64_t at = curve.size();
        curve.resize(at + take);
        std::copy_n(chunk.unorm16.begin(), 3 * take, curve.unorm16().begin() + long(3 * at));
    }
    const Measured biased = measure(*volume, curve.positions(), h, m);
    EXPECT_GT(biased.ratio, 1.5);
    EXPECT_LT(biased.passFraction, 0.9);
}

TEST(SetAccuracy, InMemoryPrefixesOfScheduledCloudsAreUnbiased) {
    // The sampler shuffles within chunks of chunkSamples; a scheduled chunk
    // is a piece of such a shuffled, independent sample, so any in-memory
    // prefix is unbiased too, one inside the first chunks included.
    auto volume = testVolume();
    const PointCloud cloud = setCloud(*volume, 1000000, "4K..256K");
    for (uint64_t m : {uint64_t(6000), uint64_t(100000)}) {
        const Measured r = measure(*volume, cloud.positions().subblock(0, m), cloud.header(), m);
        EXPECT_NEAR(r.ratio, 1.0, 0.15) << m;
        EXPECT_GT(r.passFraction, 0.98) << m;
    }
}

TEST(SetAccuracy, SetCodedFilesHaveThePredictedError) {
    // Read back from files, set-coded clouds have the RMS error Monte Carlo
    // predicts against the exact image, and per pixel they follow the cell
    // reference. (Against the exact image, per-pixel z-scores fail in the
    // pixels at the edge of the kernel support that take a sliver of the
    // cells on the density's ramp to zero: a fifth of a sample expected
    // there, a sample and a fifth with cells, 0.06 gray levels at 48 x 40.)
    auto volume = testVolume();
    const auto dir = std::filesystem::temp_directory_path() /
                     ("mcvr-set-accuracy-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const ImageSize size{48, 40};
    const Camera camera(volume->info(), ViewParams{}, size);
    for (uint64_t samples : {uint64_t(500000), uint64_t(1000000), uint64_t(4000000)}) {
        const auto path = dir / "cloud.mcpc";
        saveCloud(path, setCloud(*volume, samples, "4K..64K"));
        const PointCloud read = readCloud(path);
        const Measured r = measure(*volume, read.positions(), read.header(), read.size());
        Accumulator acc(size);
        acc.add(read.header(), read.positions(), camera);
        const auto cells =
            cellReference(*volume, KernelType::Tent, read.header().precision, 2, camera);
        const double pass = fractionWithin(zScores(acc.intensity(), cells, read.size()), 3.0);
        std::printf(
            "%llu samples: RMS error %.3f of the predicted; z-scores within 3: %.4f "
            "against the exact image, %.4f against the cells\n",
            (unsigned long long)samples, r.ratio, r.passFraction, pass);
        EXPECT_NEAR(r.ratio, 1.0, 0.1) << samples;
        EXPECT_GT(pass, 0.99) << samples;
    }
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mcvr
