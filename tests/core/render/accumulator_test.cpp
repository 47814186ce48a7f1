#include "core/render/accumulator.h"

#include <numeric>

#include <gtest/gtest.h>

#include "core/util/error.h"
#include "core/util/parallel.h"
#include "render_test_util.h"

namespace mcvr {
namespace {

using test::Positions;
using test::testHeader;

constexpr PositionEncoding kEncodings[] = {PositionEncoding::UNorm16, PositionEncoding::Float32};

ViewParams tilted(bool perspective = false) {
    ViewParams v;
    v.azimuthDeg = 30;
    v.elevationDeg = 20;
    v.perspective = perspective;
    return v;
}

uint64_t sum(std::span<const uint32_t> counts) {
    return std::accumulate(counts.begin(), counts.end(), uint64_t(0));
}

TEST(Accumulator, HandPlacedSamplesLandInTheirPixels) {
    for (PositionEncoding e : kEncodings) {
        for (double az : {0.0, 90.0, 30.0}) {
            SCOPED_TRACE(testing::Message() << encodingName(e) << " az " << az);
            const CloudHeader h = testHeader(e);
            ViewParams view;
            view.azimuthDeg = az;
            view.zoom = 4;  // every target inside the unorm16 frame, so none is clamped
            const Camera camera(h.volume, view, {16, 12});
            struct Target {
                int u, v, copies;
            };
            const Target targets[] = {{0, 0, 1}, {15, 0, 2}, {0, 11, 3}, {15, 11, 4}, {8, 6, 5}};
            Positions p{e, {}, {}};
            for (const Target& t : targets)
                for (int c = 0; c < t.copies; ++c)
                    p.push(h, test::pixelCentre(h, camera, t.u, t.v, 0.3 * c));
            Accumulator acc({16, 12});
            acc.add(h, p.block(), camera);
            std::vector<uint32_t> expected(16 * 12, 0);
            for (const Target& t : targets) expected[size_t(t.v * 16 + t.u)] = uint32_t(t.copies);
            EXPECT_EQ(std::vector<uint32_t>(acc.counts().begin(), acc.counts().end()), expected);
            EXPECT_EQ(acc.total(), 15u);
        }
    }
}

TEST(Accumulator, SamplesOutsideTheImageCountOnlyInTotal) {
    for (PositionEncoding e : kEncodings) {
        SCOPED_TRACE(encodingName(e));
        const CloudHeader h = testHeader(e);
        ViewParams view = tilted();
        view.zoom = 3;  // the window sees the middle of the volume only
        const Camera camera(h.volume, view, {40, 30});
        const Positions p =
            test::randomPositions(h, 20000, 11, glm::dvec3(-1.0), glm::dvec3(10, 20, 30));
        Accumulator acc({40, 30});
        acc.add(h, p.block(), camera);
        EXPECT_EQ(acc.total(), 20000u);
        const uint64_t inside = sum(acc.counts());
        EXPECT_GT(inside, 1000u);
        EXPECT_LT(inside, 19000u);
        EXPECT_EQ(std::vector<uint32_t>(acc.counts().begin(), acc.counts().end()),
                  test::scalarCounts(h, p, camera));
        const std::vector<float> i = acc.intensity();
        const double share = std::accumulate(i.begin(), i.end(), 0.0);
        EXPECT_NEAR(share, double(inside) / 20000.0, 1e-6);
    }
}

TEST(Accumulator, ParallelAddEqualsTheScalarLoop) {
    // Large enough to be split over workers (when the machine has several).
    for (PositionEncoding e : kEncodings) {
        for (bool perspective : {false, true}) {
            SCOPED_TRACE(testing::Message() << encodingName(e) << " perspective " << perspective);
            const CloudHeader h = testHeader(e);
            ViewParams view = tilted(perspective);
            view.distance = 2.0;
            const Camera camera(h.volume, view, {128, 96});
            const Positions p =
                test::randomPositions(h, 600000, 5, glm::dvec3(-1.0), glm::dvec3(10, 20, 30));
            Accumulator acc({128, 96});
            acc.add(h, p.block(), camera);
            EXPECT_EQ(acc.total(), p.size());
            const std::vector<uint32_t> expected = test::scalarCounts(h, p, camera);
            EXPECT_EQ(std::vector<uint32_t>(acc.counts().begin(), acc.counts().end()), expected);
            EXPECT_GT(sum(acc.counts()), p.size() / 2);
        }
    }
    RecordProperty("workers", workerCount());
}

TEST(Accumulator, ProgressiveAddsEqualOneAdd) {
    const CloudHeader h = testHeader(PositionEncoding::UNorm16);
    const Camera camera(h.volume, tilted(), {64, 64});
    const Positions p = test::randomPositions(h, 300001, 9, glm::dvec3(0), glm::dvec3(9, 19, 29));
    const PositionBlock all = p.block();
    Accumulator whole({64, 64});
    whole.add(h, all, camera);
    Accumulator halves({64, 64});
    halves.add(h, all.subblock(0, 150000), camera);
    halves.add(h, all.subblock(150000, all.count - 150000), camera);
    Accumulator chunks({64, 64});
    for (uint64_t first = 0; first < all.count; first += 65536)
        chunks.add(h, all.subblock(first, std::min<uint64_t>(65536, all.count - first)), camera);
    EXPECT_EQ(halves.total(), whole.total());
    EXPECT_EQ(chunks.total(), whole.total());
    EXPECT_TRUE(std::ranges::equal(halves.counts(), whole.counts()));
    EXPECT_TRUE(std::ranges::equal(chunks.counts(), whole.counts()));
}

TEST(Accumulator, PointsBehindThePerspectiveEyeAreDroppedButCounted) {
    const CloudHeader h = testHeader(PositionEncoding::Float32);
    ViewParams view;
    view.perspective = true;
    view.distance = 0.3;  // the eye inside the box, at world z = -0.3 R0
    const Camera camera(h.volume, view, {32, 32});
    Positions p{PositionEncoding::Float32, {}, {}};
    for (int k = 0; k < 100; ++k) p.push(h, {4.5, 9.5, 1.0});  // behind the eye, on axis
    p.push(h, {4.5, 9.5, 28.0});                               // in front, on axis
    Accumulator acc({32, 32});
    acc.add(h, p.block(), camera);
    EXPECT_EQ(acc.total(), 101u);
    EXPECT_EQ(sum(acc.counts()), 1u);
}

TEST(Accumulator, CountsStayExactBeyondFloatPrecision) {
    // 2^24 + 5 samples in one pixel: a float counter would stop at 2^24.
    const CloudHeader h = testHeader(PositionEncoding::UNorm16);
    const Camera camera(h.volume, tilted(), {32, 32});
    Positions one{PositionEncoding::UNorm16, {}, {}};
    one.push(h, test::pixelCentre(h, camera, 15, 17));
    Positions many{PositionEncoding::UNorm16, {}, {}};
    const size_t n = size_t(1) << 20;
    for (size_t k = 0; k < n; ++k)
        many.unorm16.insert(many.unorm16.end(), one.unorm16.begin(), one.unorm16.end());
    Accumulator acc({32, 32});
    for (int r = 0; r < 16; ++r) acc.add(h, many.block(), camera);
    for (int r = 0; r < 5; ++r) acc.add(h, one.block(), camera);
    const uint64_t expected = (uint64_t(1) << 24) + 5;
    EXPECT_EQ(acc.counts()[17 * 32 + 15], expected);
    EXPECT_EQ(acc.total(), expected);
    EXPECT_EQ(sum(acc.counts()), expected);
    EXPECT_FALSE(acc.overflowed());
    EXPECT_EQ(acc.intensity()[17 * 32 + 15], 1.0f);
}

TEST(Accumulator, SaturatesInsteadOfWrappingAndSaysSo) {
    const CloudHeader h = testHeader(PositionEncoding::Float32);
    const Camera camera(h.volume, tilted(), {8, 8});
    std::vector<uint32_t> counts(64, 0);
    counts[10] = Accumulator::kMaxCount - 3;
    counts[20] = 7;
    Accumulator acc =
        Accumulator::fromCounts({8, 8}, counts, uint64_t(Accumulator::kMaxCount) + 10);
    EXPECT_FALSE(acc.overflowed());
    Positions p{PositionEncoding::Float32, {}, {}};
    for (int k = 0; k < 5; ++k) p.push(h, test::pixelCentre(h, camera, 10 % 8, 10 / 8));
    for (int k = 0; k < 2; ++k) p.push(h, test::pixelCentre(h, camera, 20 % 8, 20 / 8));
    acc.add(h, p.block(), camera);
    EXPECT_EQ(acc.counts()[10], Accumulator::kMaxCount);
    EXPECT_EQ(acc.counts()[20], 9u);  // other pixels stay exact
    EXPECT_TRUE(acc.overflowed());
    EXPECT_EQ(acc.total(), uint64_t(Accumulator::kMaxCount) + 17);
}

TEST(Accumulator, FromCountsChecksWhatItRestores) {
    EXPECT_THROW(Accumulator::fromCounts({4, 4}, std::vector<uint32_t>(15, 0), 0), ArgumentError);
    std::vector<uint32_t> counts(16, 1);
    EXPECT_THROW(Accumulator::fromCounts({4, 4}, counts, 15), ArgumentError);
    const Accumulator acc = Accumulator::fromCounts({4, 4}, counts, 32);
    EXPECT_EQ(acc.total(), 32u);
    EXPECT_EQ(acc.intensity()[3], 1.0f / 32);
    counts[0] = Accumulator::kMaxCount;
    EXPECT_TRUE(Accumulator::fromCounts({4, 4}, counts, uint64_t(1) << 33).overflowed());
}

TEST(Accumulator, IntensityIsTheShareOfAllSamplesAndResetEmpties) {
    const CloudHeader h = testHeader(PositionEncoding::Float32);
    const Camera camera(h.volume, tilted(), {4, 4});
    Positions p{PositionEncoding::Float32, {}, {}};
    p.push(h, test::pixelCentre(h, camera, 1, 2));
    p.push(h, test::pixelCentre(h, camera, 1, 2));
    p.push(h, test::pixelCentre(h, camera, 3, 0));
    p.push(h, {1e6, 0, 0});  // far outside
    Accumulator acc({4, 4});
    EXPECT_EQ(acc.intensity(), std::vector<float>(16, 0.0f));
    acc.add(h, p.block(), camera);
    const std::vector<float> i = acc.intensity();
    EXPECT_EQ(i[2 * 4 + 1], 0.5f);
    EXPECT_EQ(i[0 * 4 + 3], 0.25f);
    EXPECT_EQ(std::accumulate(i.begin(), i.end(), 0.0f), 0.75f);
    acc.reset();
    EXPECT_EQ(acc.total(), 0u);
    EXPECT_EQ(sum(acc.counts()), 0u);
    EXPECT_EQ(acc.size(), (ImageSize{4, 4}));
}

TEST(Accumulator, RejectsMismatchedCameraAndEmptyBlocks) {
    const CloudHeader h = testHeader(PositionEncoding::UNorm16);
    Accumulator acc({16, 16});
    const Camera other(h.volume, ViewParams{}, {16, 8});
    PositionBlock empty;
    EXPECT_NO_THROW(acc.add(h, empty, Camera(h.volume, ViewParams{}, {16, 16})));
    EXPECT_THROW(acc.add(h, empty, other), ArgumentError);
    PositionBlock hollow;
    hollow.count = 10;
    EXPECT_THROW(acc.add(h, hollow, Camera(h.volume, ViewParams{}, {16, 16})), ArgumentError);
    EXPECT_EQ(acc.total(), 0u);
    EXPECT_THROW(Accumulator({0, 4}), ArgumentError);
}

}  // namespace
}  // namespace mcvr
