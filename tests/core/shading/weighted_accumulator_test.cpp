// The weighted accumulator against the obvious per-sample loop (decode,
// project, shade, depth-cue, sum in double), against the X-ray accumulator
// when every weight is 1, its independence of how blocks are split, its
// stated precision at 2^26 samples into one pixel, its own error estimate
// and its input checks.

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/render/accumulator.h"
#include "core/render/weighted_accumulator.h"
#include "core/shading/lambert_shading.h"
#include "core/shading/normal_encoding.h"
#include "core/shading/shading_table.h"
#include "core/util/error.h"
#include "tests/core/render/render_test_util.h"

namespace mcvr {
namespace {

std::vector<uint8_t> randomNormals(uint64_t n, uint64_t seed, bool withFlags) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g;
    std::vector<uint8_t> bytes(2 * n);
    for (uint64_t k = 0; k < n; ++k) {
        const uint16_t code =
            withFlags && k % 17 == 0 ? kNoNormal : encodeOct16(glm::dvec3(g(rng), g(rng), g(rng)));
        storeOct16(&bytes[2 * k], code);
    }
    return bytes;
}

ShadingScene sceneWithAmbient() {
    ShadingScene s;
    s.lights = defaultLights();
    s.ambient = {0.05, 0.1, 0.0};
    return validatedScene(s);
}

/// The obvious loop, in double: sums (W*H*C), counts and squares.
struct Obvious {
    std::vector<double> sums;
    std::vector<uint64_t> counts;
    double squares[3] = {0, 0, 0};
};

Obvious obviousImage(const CloudHeader& h, const test::Positions& p,
                     const std::vector<uint8_t>& normals, const Camera& camera,
                     const ShadingScene& scene, int channels) {
    const ImageSize s = camera.size();
    Obvious o;
    o.sums.assign(size_t(s.pixels() * channels), 0.0);
    o.counts.assign(size_t(s.pixels()), 0);
    for (uint64_t k = 0; k < p.size(); ++k) {
        const glm::dvec3 world = h.volume.indexToWorld(p.voxelIndex(h, k));
        const glm::dvec2 xy = camera.project(world);
        if (!(xy.x >= 0 && xy.x < s.width && xy.y >= 0 && xy.y < s.height)) continue;
        const size_t pixel = size_t(std::floor(xy.y) * s.width + std::floor(xy.x));
        const double d =
            depthCueFactor(scene.depthCue, glm::dot(world, camera.forward()) / camera.radius());
        const glm::dvec3 shade =
            channels == 3 ? lambertShading(scene, decodeOct16(loadOct16(&normals[2 * k])))
                          : glm::dvec3(1.0);
        ++o.counts[pixel];
        for (int c = 0; c < channels; ++c) {
            o.sums[pixel * size_t(channels) + size_t(c)] += shade[c] * d;
            o.squares[c] += shade[c] * d * shade[c] * d;
        }
    }
    return o;
}

TEST(WeightedAccumulator, MatchesTheObviousLoop) {
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32})
        for (bool perspective : {false, true})
            for (DepthCue cue : {DepthCue{}, DepthCue{DepthCueKind::Linear, 1.0},
                                 DepthCue{DepthCueKind::Exponential, 1.7}})
                for (int channels : {1, 3}) {
                    SCOPED_TRACE(testing::Message()
                                 << encodingName(e) << (perspective ? " perspective " : " ortho ")
                                 << depthCueName(cue.kind) << " " << channels << " channels");
                    const CloudHeader h = test::testHeader(e);
                    const auto p = test::randomPositions(h, 60000, 11, glm::dvec3(-1.0),
                                                         glm::dvec3(10.0, 20.0, 30.0));
                    const auto normals = randomNormals(p.size(), 12, true);
                    ViewParams view{33.0, -21.0, 1.2, perspective, 40.0, 2.5};
                    const Camera camera(h.volume, view, {37, 29});
                    ShadingScene scene = sceneWithAmbient();
                    scene.depthCue = cue;
                    const ShadingTable table(scene);
                    WeightedAccumulator acc(camera.size(), channels);
                    acc.add(h, p.block(), channels == 3 ? normals : std::vector<uint8_t>{}, camera,
                            {channels == 3 ? &table : nullptr, cue});
                    const Obvious o = obviousImage(h, p, normals, camera, scene, channels);
                    ASSERT_EQ(acc.total(), p.size());
                    for (size_t i = 0; i < o.counts.size(); ++i)
                        ASSERT_EQ(acc.counts()[i], o.counts[i]);
                    for (size_t i = 0; i < o.sums.size(); ++i)
                        ASSERT_NEAR(acc.sums()[i], o.sums[i], 1e-5 * (1.0 + o.sums[i])) << i;
                    for (int c = 0; c < channels; ++c)
                        EXPECT_NEAR(acc.sumOfSquares(c), o.squares[c], 1e-5 * o.squares[c]);
                }
}

TEST(WeightedAccumulator, LargeImagesMatchTheObviousLoopToo) {
    // 2048 x 1024 pixels of float partial sums do not fit the caches, even
    // in one channel for one worker: the samples are splatted band by band.
    for (DepthCue cue : {DepthCue{}, DepthCue{DepthCueKind::Linear, 1.0}})
        for (int channels : {1, 3}) {
            SCOPED_TRACE(testing::Message() << depthCueName(cue.kind) << " " << channels);
            const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
            const auto p = test::randomPositions(h, 400000, 13, glm::dvec3(-1.0),
                                                 glm::dvec3(10.0, 20.0, 30.0));
            const auto normals = randomNormals(p.size(), 14, true);
            const Camera camera(h.volume, {20.0, 10.0, 1.5}, {2048, 1024});
            ShadingScene scene = sceneWithAmbient();
            scene.depthCue = cue;
            const ShadingTable table(scene);
            WeightedAccumulator acc(camera.size(), channels);
            const SampleWeighting weighting{channels == 3 ? &table : nullptr, cue};
            acc.add(h, p.block(), channels == 3 ? normals : std::vector<uint8_t>{}, camera,
                    weighting);
            const Obvious o = obviousImage(h, p, normals, camera, scene, channels);
            ASSERT_EQ(acc.total(), p.size());
            for (size_t i = 0; i < o.counts.size(); ++i) ASSERT_EQ(acc.counts()[i], o.counts[i]);
            for (size_t i = 0; i < o.sums.size(); ++i)
                ASSERT_NEAR(acc.sums()[i], o.sums[i], 1e-5 * (1.0 + o.sums[i])) << i;
            for (int c = 0; c < channels; ++c)
                EXPECT_NEAR(acc.sumOfSquares(c), o.squares[c], 1e-5 * o.squares[c]);
            // A second image of the same samples has the same bits.
            WeightedAccumulator again(camera.size(), channels);
            again.add(h, p.block(), channels == 3 ? normals : std::vector<uint8_t>{}, camera,
                      weighting);
            EXPECT_TRUE(std::ranges::equal(again.sums(), acc.sums()));
            EXPECT_EQ(again.sumOfSquares(0), acc.sumOfSquares(0));
        }
}

TEST(WeightedAccumulator, UnitWeightsGiveTheXrayImage) {
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    const auto p = test::randomPositions(h, 300000, 5, glm::dvec3(-1.0), glm::dvec3(10, 20, 30));
    const Camera camera(h.volume, {10.0, 80.0}, {16, 12});
    Accumulator xray(camera.size());
    xray.add(h, p.block(), camera);
    WeightedAccumulator acc(camera.size(), 1);
    acc.add(h, p.block(), {}, camera, {});
    for (size_t i = 0; i < acc.counts().size(); ++i) {
        ASSERT_EQ(acc.counts()[i], xray.counts()[i]);
        ASSERT_EQ(acc.sums()[i], double(xray.counts()[i]));  // float sums of 1 are exact
    }
    EXPECT_EQ(acc.intensity(), xray.intensity());
    EXPECT_EQ(quantize(acc), quantize(xray));
    EXPECT_NEAR(estimatedRmsGray(acc), estimatedRmsGray(xray), 1e-9);
}

TEST(WeightedAccumulator, BlockSplitsChangeOnlyRounding) {
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    const auto p = test::randomPositions(h, 400000, 6, glm::dvec3(-1.0), glm::dvec3(10, 20, 30));
    const auto normals = randomNormals(p.size(), 7, false);
    const Camera camera(h.volume, {0.0, 0.0}, {8, 8});
    const ShadingTable table(sceneWithAmbient());
    const SampleWeighting weighting{&table, {DepthCueKind::Linear, 1.0}};
    WeightedAccumulator whole({8, 8}, 3), pieces({8, 8}, 3);
    whole.add(h, p.block(), normals, camera, weighting);
    for (uint64_t first = 0, n = 1; first < p.size(); first += n, n = n * 3 + 1) {
        n = std::min<uint64_t>(n, p.size() - first);
        pieces.add(h, p.block().subblock(first, n),
                   std::span<const uint8_t>(normals).subspan(2 * first, 2 * n), camera, weighting);
    }
    EXPECT_EQ(pieces.total(), whole.total());
    for (size_t i = 0; i < whole.counts().size(); ++i)
        EXPECT_EQ(pieces.counts()[i], whole.counts()[i]);
    // Both are within the stated bound of the exact sum (measured: 1e-6 apart).
    const double bound = (WeightedAccumulator::kFloatRun - 1) * std::ldexp(1.0, -24);
    for (size_t i = 0; i < whole.sums().size(); ++i)
        EXPECT_NEAR(pieces.sums()[i], whole.sums()[i], 2 * bound * whole.sums()[i]);
}

TEST(WeightedAccumulator, PrecisionHoldsAt2To26SamplesIntoOnePixel) {
    // 2^20 samples at one point, each with a random normal under the three
    // default lights and an ambient 1, added 64 times: 2^26 samples of
    // weights 1 .. 2.7 in one pixel, whose sum passes 2^24 early.
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    test::Positions p{PositionEncoding::UNorm16, {}, {}};
    const uint64_t n = uint64_t(1) << 20;
    for (uint64_t k = 0; k < n; ++k) p.push(h, glm::dvec3(4.5, 9.5, 14.5));
    const auto normals = randomNormals(n, 8, false);
    ShadingScene scene;
    scene.lights = defaultLights();
    scene.ambient = glm::dvec3(1.0);
    const ShadingTable table(scene);
    const Camera camera(h.volume, {}, {4, 4});
    WeightedAccumulator acc(camera.size(), 3);
    for (int r = 0; r < 64; ++r) acc.add(h, p.block(), normals, camera, {&table, {}});

    double exact[3] = {0, 0, 0};
    float naive[3] = {0, 0, 0};
    for (uint64_t k = 0; k < n; ++k)
        for (int c = 0; c < 3; ++c) exact[c] += table.entry(loadOct16(&normals[2 * k]))[c];
    for (int r = 0; r < 64; ++r)
        for (uint64_t k = 0; k < n; ++k)
            for (int c = 0; c < 3; ++c) naive[c] += table.entry(loadOct16(&normals[2 * k]))[c];
    const double bound = (WeightedAccumulator::kFloatRun - 1) * std::ldexp(1.0, -24);
    size_t pixel = 0;
    while (acc.counts()[pixel] == 0) ++pixel;
    ASSERT_EQ(acc.counts()[pixel], uint64_t(1) << 26);
    for (int c = 0; c < 3; ++c) {
        const double expected = 64.0 * exact[c];
        const double error = std::abs(acc.sums()[pixel * 3 + size_t(c)] - expected) / expected;
        const double naiveError = std::abs(double(naive[c]) - expected) / expected;
        std::printf(
            "channel %d at 2^26 samples in one pixel: relative error %.2e (bound %.2e); "
            "one float sum: %.2e\n",
            c, error, bound, naiveError);
        EXPECT_LT(error, bound);
        EXPECT_GT(naiveError, 100 * bound);
    }
}

TEST(WeightedAccumulator, LargeImagesKeepThePrecisionAbove2To24SamplesIntoOnePixel) {
    // As above in a 2048^2 image, splatted band by band: 2^25 samples.
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    test::Positions p{PositionEncoding::UNorm16, {}, {}};
    const uint64_t n = uint64_t(1) << 20;
    for (uint64_t k = 0; k < n; ++k) p.push(h, glm::dvec3(4.5, 9.5, 14.5));
    const auto normals = randomNormals(n, 9, false);
    ShadingScene scene;
    scene.lights = defaultLights();
    scene.ambient = glm::dvec3(1.0);
    const ShadingTable table(scene);
    const Camera camera(h.volume, {}, {2048, 2048});
    WeightedAccumulator acc(camera.size(), 3);
    for (int r = 0; r < 32; ++r) acc.add(h, p.block(), normals, camera, {&table, {}});
    double exact[3] = {0, 0, 0};
    for (uint64_t k = 0; k < n; ++k)
        for (int c = 0; c < 3; ++c) exact[c] += table.entry(loadOct16(&normals[2 * k]))[c];
    const double bound = (WeightedAccumulator::kFloatRun - 1) * std::ldexp(1.0, -24);
    size_t pixel = 0;
    while (acc.counts()[pixel] == 0) ++pixel;
    ASSERT_EQ(acc.counts()[pixel], uint64_t(1) << 25);
    for (int c = 0; c < 3; ++c) {
        const double expected = 32.0 * exact[c];
        EXPECT_LT(std::abs(acc.sums()[pixel * 3 + size_t(c)] - expected) / expected, bound);
    }
}

TEST(WeightedAccumulator, EstimatedErrorIsTheMeanPixelVariance) {
    const CloudHeader h = test::testHeader(PositionEncoding::Float32);
    const auto p = test::randomPositions(h, 50000, 9, glm::dvec3(2.0), glm::dvec3(7, 15, 25));
    const auto normals = randomNormals(p.size(), 10, true);
    const Camera camera(h.volume, {90.0, 0.0}, {10, 9});
    ShadingScene scene = sceneWithAmbient();
    scene.depthCue = {DepthCueKind::Exponential, 0.5};
    const ShadingTable table(scene);
    WeightedAccumulator acc(camera.size(), 3);
    acc.add(h, p.block(), normals, camera, {&table, scene.depthCue});
    // Per pixel: (S2 / M - I^2) / M, with S2 from the obvious loop per pixel.
    std::vector<double> s2(acc.sums().size(), 0.0);
    for (uint64_t k = 0; k < p.size(); ++k) {
        const glm::dvec3 world = h.volume.indexToWorld(p.voxelIndex(h, k));
        const glm::dvec2 xy = camera.project(world);
        if (!(xy.x >= 0 && xy.x < 10 && xy.y >= 0 && xy.y < 9)) continue;
        const size_t pixel = size_t(std::floor(xy.y) * 10 + std::floor(xy.x));
        const double d =
            depthCueFactor(scene.depthCue, glm::dot(world, camera.forward()) / camera.radius());
        const glm::dvec3 s = lambertShading(scene, decodeOct16(loadOct16(&normals[2 * k])));
        for (int c = 0; c < 3; ++c) s2[3 * pixel + size_t(c)] += s[c] * d * s[c] * d;
    }
    const double m = double(acc.total());
    double mean = 0.0;
    for (size_t i = 0; i < s2.size(); ++i) {
        const double intensity = acc.sums()[i] / m;
        mean += (s2[i] / m - intensity * intensity) / m / double(s2.size());
    }
    EXPECT_NEAR(estimatedRmsGray(acc), std::sqrt(mean) * grayScale(camera.size()), 1e-4);
    WeightedAccumulator empty(camera.size(), 3);
    EXPECT_TRUE(std::isinf(estimatedRmsGray(empty)));
}

TEST(WeightedAccumulator, QuantizesEachChannelWithEq15) {
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    const auto p = test::randomPositions(h, 20000, 3, glm::dvec3(-1.0), glm::dvec3(10, 20, 30));
    const auto normals = randomNormals(p.size(), 4, false);
    const Camera camera(h.volume, {}, {6, 5});
    const ShadingTable table(sceneWithAmbient());
    WeightedAccumulator acc(camera.size(), 3);
    acc.add(h, p.block(), normals, camera, {&table, {}});
    const std::vector<float> intensity = acc.intensity();
    const std::vector<uint8_t> q = quantize(acc, 0.25);
    ASSERT_EQ(q.size(), 90u);
    for (int c = 0; c < 3; ++c) {
        std::vector<float> plane;
        for (size_t i = size_t(c); i < intensity.size(); i += 3) plane.push_back(intensity[i]);
        const std::vector<uint8_t> expected = quantize(plane, camera.size(), 0.25);
        for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(q[3 * i + size_t(c)], expected[i]);
    }
    acc.reset();
    EXPECT_EQ(acc.total(), 0u);
    EXPECT_EQ(quantize(acc), std::vector<uint8_t>(90, 0));
}

TEST(WeightedAccumulator, RefusesInputsThatDoNotFit) {
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    const auto p = test::randomPositions(h, 10, 3, glm::dvec3(0.0), glm::dvec3(9, 19, 29));
    const auto normals = randomNormals(p.size(), 4, false);
    const Camera camera(h.volume, {}, {6, 5});
    const ShadingTable table(sceneWithAmbient());
    EXPECT_THROW(WeightedAccumulator({6, 5}, 2), ArgumentError);
    EXPECT_THROW(WeightedAccumulator({0, 5}, 3), ArgumentError);
    WeightedAccumulator rgb({6, 5}, 3), gray({6, 5}, 1), other({5, 5}, 3);
    EXPECT_THROW(rgb.add(h, p.block(), normals, camera, {}), ArgumentError);
    EXPECT_THROW(gray.add(h, p.block(), {}, camera, {&table, {}}), ArgumentError);
    EXPECT_THROW(
        rgb.add(h, p.block(), std::span<const uint8_t>(normals).first(19), camera, {&table, {}}),
        ArgumentError);
    EXPECT_THROW(other.add(h, p.block(), normals, camera, {&table, {}}), ArgumentError);
    EXPECT_THROW(gray.add(h, p.block(), {}, camera, {nullptr, {DepthCueKind::Exponential, -1}}),
                 ArgumentError);
    PositionBlock empty = p.block();
    empty.unorm16 = nullptr;
    EXPECT_THROW(gray.add(h, empty, {}, camera, {}), ArgumentError);
    EXPECT_EQ(gray.total(), 0u);
}

}  // namespace
}  // namespace mcvr
