// The weight factors of a block against their scalar form: the same bits
// without a cue and for the linear one, within two units in the last place
// for the exponential one; zero for the samples outside the image.

#include "core/render/sample_weights.h"

#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/render/pixel_indices.h"
#include "core/render/pixel_map.h"
#include "tests/core/render/render_test_util.h"

namespace mcvr {
namespace {

int32_t bitsOf(float f) {
    int32_t b;
    std::memcpy(&b, &f, 4);
    return b;
}

struct Block {
    std::vector<uint32_t> index;
    std::vector<float> fast, slow;
};

template <typename Stored>
Block factors(const SampleWeights& weights, const PixelIndexer& indexer,
              const std::vector<Stored>& q, int stride) {
    const int n = int(q.size() / 3);
    Block b{std::vector<uint32_t>(size_t(n)), std::vector<float>(size_t(stride * n + 1), -1.0f),
            std::vector<float>(size_t(stride * n), 0.0f)};
    indexer.project(q.data(), n, b.index.data());
    // Uneven pieces: every length of a last, partial group.
    for (int first = 0, len = 1; first < n; first += len, len = len % 23 + 1) {
        const int m = std::min(len, n - first);
        weights.fill(q.data() + 3 * first, b.index.data() + first, m, indexer.outside(), stride,
                     b.fast.data() + stride * first);
    }
    weights.fillScalar(q.data(), b.index.data(), n, indexer.outside(), stride, b.slow.data());
    return b;
}

void expectFactors(const Block& b, int stride, uint32_t outside, int ulps) {
    EXPECT_EQ(b.fast.back(), -1.0f) << "wrote past the end";
    int outsideSeen = 0;
    for (size_t k = 0; k < b.index.size(); ++k) {
        const bool inside = b.index[k] != outside;
        outsideSeen += !inside;
        for (int c = 0; c < stride; ++c) {
            const float f = b.fast[stride * k + size_t(c)], s = b.slow[stride * k + size_t(c)];
            ASSERT_LE(std::abs(bitsOf(f) - bitsOf(s)), ulps)
                << "sample " << k << " lane " << c << ": " << f << " against " << s;
            if (!inside) {
                ASSERT_EQ(f, 0.0f);
            }
        }
        ASSERT_EQ(b.fast[stride * k + size_t(stride - 1)], inside ? 1.0f : 0.0f);
    }
    EXPECT_GT(outsideSeen, 100);
}

TEST(SampleWeights, VectorFactorsAreTheScalarOnes) {
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32})
        for (bool perspective : {false, true})
            for (DepthCue cue : {DepthCue{}, DepthCue{DepthCueKind::Linear, 1.0},
                                 DepthCue{DepthCueKind::Exponential, 1.7},
                                 DepthCue{DepthCueKind::Exponential, 60.0}})
                for (int stride : {4, 2}) {
                    SCOPED_TRACE(testing::Message()
                                 << encodingName(e) << (perspective ? " perspective " : " ortho ")
                                 << depthCueName(cue.kind) << " k " << cue.strength << " stride "
                                 << stride);
                    const CloudHeader h = test::testHeader(e);
                    const auto p = test::randomPositions(h, 20000, 21, glm::dvec3(-1.0),
                                                         glm::dvec3(10.0, 20.0, 30.0));
                    const Camera camera(h.volume, {33.0, -21.0, 2.5, perspective, 40.0, 2.5},
                                        {37, 29});
                    const PixelIndexer indexer(PixelMap::forPositions(h, e, camera), {37, 29});
                    const SampleWeights weights(h, e, camera, cue);
                    const Block b = e == PositionEncoding::UNorm16
                                        ? factors(weights, indexer, p.unorm16, stride)
                                        : factors(weights, indexer, p.float32, stride);
                    expectFactors(b, stride, indexer.outside(),
                                  cue.kind == DepthCueKind::Exponential ? 2 : 0);
                }
}

}  // namespace
}  // namespace mcvr
