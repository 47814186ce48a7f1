// The block projection against its scalar form, index for index: on random
// samples, and on samples placed within a hair of pixel edges, where a
// single-precision evaluation alone would pick the neighbouring pixel.

#include "core/render/pixel_indices.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/render/pixel_map.h"
#include "core/util/cpu_features.h"
#include "render_test_util.h"

namespace mcvr {
namespace {

struct Case {
    ViewParams view;
    ImageSize size;
};

std::vector<Case> cases() {
    std::vector<Case> out;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> angle(-180.0, 180.0), unit(0.0, 1.0);
    const ImageSize sizes[] = {{1, 1},     {37, 29},     {256, 256},
                               {512, 512}, {2048, 2048}, {4096, 3000}};
    for (const ImageSize size : sizes)
        for (int i = 0; i < 6; ++i) {
            ViewParams v;
            v.azimuthDeg = i == 0 ? 0.0 : angle(rng);
            v.elevationDeg = i == 0 ? 0.0 : angle(rng) / 2;
            v.zoom = std::exp2(4 * unit(rng) - 1);
            v.panX = i % 3 == 2 ? unit(rng) - 0.5 : 0.0;
            v.panY = i % 3 == 2 ? unit(rng) - 0.5 : 0.0;
            v.perspective = i % 2 == 1;
            v.fovDeg = 20 + 60 * unit(rng);
            v.distance = i == 5 ? 0.7 : 1.5 + 3 * unit(rng);  // 0.7: the eye inside the box
            out.push_back({v, size});
        }
    return out;
}

/// The row whose sign change marks the edge x = k (or y = k) of a pixel:
/// X - k Z in perspective, X - k orthographically.
std::array<double, 4> edgeRow(const PixelMap& map, int row, double k) {
    std::array<double, 4> e{};
    for (int i = 0; i < 4; ++i) e[size_t(i)] = map.m[size_t(4 * row + i)];
    if (map.perspective)
        for (int i = 0; i < 4; ++i) e[size_t(i)] -= k * map.m[size_t(8 + i)];
    else
        e[3] -= k;
    return e;
}

/// Random unorm16 positions, every other one moved to the stored step
/// nearest a pixel edge (of a random column or row, the image's sides
/// included): along its steepest axis, for the best of 64 steps of the
/// next steepest, so that many lie within float rounding of the edge.
std::vector<uint16_t> edgePositions(const PixelMap& map, ImageSize size, int n, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> word(0, 65535);
    std::vector<uint16_t> q(3 * size_t(n));
    for (int s = 0; s < n; ++s) {
        uint16_t* p = &q[3 * size_t(s)];
        for (int a = 0; a < 3; ++a) p[a] = uint16_t(word(rng));
        if (s % 2 == 1) continue;
        const int row = (s / 2) % 2;
        const int side = row == 0 ? size.width : size.height;
        const double k = std::uniform_int_distribution<int>(-1, side + 1)(rng);
        const auto e = edgeRow(map, row, k);
        std::array<int, 3> axes{0, 1, 2};
        std::sort(axes.begin(), axes.end(),
                  [&](int i, int j) { return std::abs(e[size_t(i)]) > std::abs(e[size_t(j)]); });
        const int steep = axes[0], next = axes[1], last = axes[2];
        double best = std::numeric_limits<double>::infinity();
        const int first = std::min<int>(p[next], 65535 - 63);
        for (int v = first; v < first + 64; ++v) {
            const double rest = e[3] + e[size_t(next)] * v + e[size_t(last)] * p[last];
            const double t = std::round(-rest / e[size_t(steep)]);
            const double residual = std::abs(rest + e[size_t(steep)] * t);
            if (t >= 0 && t <= 65535 && residual < best) {
                best = residual;
                p[steep] = uint16_t(t);
                p[next] = uint16_t(v);
            }
        }
    }
    return q;
}

/// Samples whose double coordinate lies within `gap` of an integer.
template <typename Stored>
int nearEdges(const PixelMap& map, const Stored* q, int n, double gap) {
    int near = 0;
    for (int s = 0; s < n; ++s) {
        const glm::dvec2 xy = map.apply({q[3 * s], q[3 * s + 1], q[3 * s + 2]});
        for (double c : {xy.x, xy.y})
            if (std::abs(c - std::round(c)) < gap) ++near;
    }
    return near;
}

template <typename Stored>
void expectSameIndices(const PixelIndexer& indexer, const std::vector<Stored>& q) {
    const int n = int(q.size() / 3);
    std::vector<uint32_t> fast(size_t(n) + 1, 7), slow(size_t(n) + 1, 7);
    // Uneven pieces: every length of a last, partial group of lanes.
    for (int first = 0, len = 1; first < n; first += len, len = len % 47 + 1) {
        const int m = std::min(len, n - first);
        indexer.project(q.data() + 3 * first, m, fast.data() + first);
    }
    indexer.projectScalar(q.data(), n, slow.data());
    EXPECT_EQ(fast[size_t(n)], 7u) << "wrote past the end";
    for (int s = 0; s < n; ++s)
        ASSERT_EQ(fast[size_t(s)], slow[size_t(s)])
            << "sample " << s << " (" << +q[3 * s] << ", " << +q[3 * s + 1] << ", " << +q[3 * s + 2]
            << ")";
}

TEST(PixelIndexer, Unorm16IndicesAreTheScalarOnesEvenAtPixelEdges) {
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    int cases_ = 0, nearTotal = 0;
    for (const Case& c : cases()) {
        SCOPED_TRACE(testing::Message() << toString(c.size) << " az " << c.view.azimuthDeg << " el "
                                        << c.view.elevationDeg << " zoom " << c.view.zoom
                                        << (c.view.perspective ? " persp" : ""));
        const Camera camera(h.volume, c.view, c.size);
        const PixelMap map = PixelMap::forPositions(h, PositionEncoding::UNorm16, camera);
        const PixelIndexer indexer(map, c.size);
        const auto q = edgePositions(map, c.size, 40000, uint64_t(cases_++));
        nearTotal += nearEdges(map, q.data(), int(q.size() / 3), 1e-5);
        expectSameIndices(indexer, q);
    }
    // Enough samples within float rounding of an edge for the test to mean something.
    EXPECT_GT(nearTotal, 1000);
}

/// Edge samples that the float rows, evaluated with fused multiply-adds
/// (and a float division in perspective) and no fallback, put in another
/// pixel than the double ones.
int singlePrecisionMisses(const PixelMap& map, const std::vector<uint16_t>& q) {
    int wrong = 0;
    for (size_t s = 0; s < q.size() / 3; ++s) {
        const float a = q[3 * s], b = q[3 * s + 1], c = q[3 * s + 2];
        const auto row = [&](int r) {
            const double* m = &map.m[size_t(4 * r)];
            return std::fma(float(m[2]), c,
                            std::fma(float(m[1]), b, std::fma(float(m[0]), a, float(m[3]))));
        };
        const float z = map.perspective ? row(2) : 1.0f;
        const glm::dvec2 exact = map.apply({a, b, c});
        wrong += std::floor(row(0) / z) != std::floor(exact.x) ||
                 std::floor(row(1) / z) != std::floor(exact.y);
    }
    return wrong;
}

TEST(PixelIndexer, SinglePrecisionAloneWouldMissSomeEdges) {
    // The engine's 512^2 view, both projections: enough edge samples for the
    // fallback to matter.
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    for (bool perspective : {false, true}) {
        ViewParams view{30.0, 20.0};
        view.perspective = perspective;
        const Camera camera(h.volume, view, {512, 512});
        const PixelMap map = PixelMap::forPositions(h, PositionEncoding::UNorm16, camera);
        EXPECT_GT(singlePrecisionMisses(map, edgePositions(map, {512, 512}, 200000, 9)), 10)
            << (perspective ? "perspective" : "orthographic");
        if (hasAvx512Dq()) {
            EXPECT_TRUE(PixelIndexer(map, {512, 512}).singlePrecision());
        }
    }
}

TEST(PixelIndexer, Float32IndicesAreTheScalarOnes) {
    const CloudHeader h = test::testHeader(PositionEncoding::Float32);
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<float> coordinate(-3.0f, 33.0f);
    for (const Case& c : cases()) {
        const Camera camera(h.volume, c.view, c.size);
        const PixelMap map = PixelMap::forPositions(h, PositionEncoding::Float32, camera);
        std::vector<float> q(3 * 30000);
        for (float& v : q) v = coordinate(rng);
        q[7] = std::numeric_limits<float>::quiet_NaN();
        q[30] = std::numeric_limits<float>::infinity();
        q[62] = -std::numeric_limits<float>::infinity();
        expectSameIndices(PixelIndexer(map, c.size), q);
    }
}

TEST(PixelIndexer, OutsideIsThePixelCount) {
    const CloudHeader h = test::testHeader(PositionEncoding::UNorm16);
    const Camera camera(h.volume, ViewParams{}, {40, 30});
    const PixelIndexer indexer(PixelMap::forPositions(h, PositionEncoding::UNorm16, camera),
                               {40, 30});
    EXPECT_EQ(indexer.outside(), 1200u);
    // The frame's corner projects outside a zoomed-in window.
    const uint16_t corner[3] = {0, 0, 0};
    uint32_t index = 0;
    const Camera zoomed(h.volume, ViewParams{0.0, 0.0, 4.0}, {40, 30});
    PixelIndexer(PixelMap::forPositions(h, PositionEncoding::UNorm16, zoomed), {40, 30})
        .project(corner, 1, &index);
    EXPECT_EQ(index, 1200u);
}

}  // namespace
}  // namespace mcvr
