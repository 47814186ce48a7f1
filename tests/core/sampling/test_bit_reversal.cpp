// The pass that moves QMC and hybrid samples from sorted order j to
// generation order k = reverse_m(j): equal to moving each element on its
// own, on the small path (m < 12) and the tiled one, for both position sizes.

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "core/sampling/bit_reversal.h"
#include "core/sampling/radical_inverse.h"

namespace mcvr {
namespace {

// Element j - 1 holds bytes that name j, so any misplaced element shows.
std::vector<std::byte> sortedElements(int m, size_t bytes) {
    const uint64_t n = (uint64_t(1) << m) - 1;
    std::vector<std::byte> v(n * bytes);
    for (uint64_t j = 1; j <= n; ++j)
        for (size_t b = 0; b < bytes; ++b)
            v[(j - 1) * bytes + b] = std::byte((j * 0x9e3779b97f4a7c15ull) >> (8 * (b % 8)));
    return v;
}

TEST(BitReversal, MovesEveryElementToItsReversedIndex) {
    for (size_t bytes : {size_t(6), size_t(12)}) {
        for (int m : {0, 1, 2, 3, 7, 11, 12, 13, 16, 17}) {
            const std::vector<std::byte> sorted = sortedElements(m, bytes);
            std::vector<std::byte> expected(sorted.size());
            for (uint64_t j = 1; j < (uint64_t(1) << m); ++j)
                std::memcpy(&expected[(reverseBits(j, m) - 1) * bytes], &sorted[(j - 1) * bytes],
                            bytes);
            std::vector<std::byte> moved = sorted;
            permuteBitReversed(moved, bytes, m);
            EXPECT_TRUE(moved == expected) << "m = " << m << ", " << bytes << " bytes";
            permuteBitReversed(moved, bytes, m);
            EXPECT_TRUE(moved == sorted) << "not an involution: m = " << m;
        }
    }
}

TEST(BitReversal, PutsACloudInGenerationOrder) {
    CloudHeader header;
    header.volume.dims = {4, 4, 4};
    header.frame.hi = glm::dvec3(4.0);
    header.sampleCount = (1u << 14) - 1;
    PointCloud cloud(header);
    for (uint64_t j = 1; j <= cloud.size(); ++j)
        cloud.set(j - 1, glm::dvec3(double(j % 4), double(j / 4 % 4), double(j / 16 % 4)));
    const std::vector<uint16_t> sorted(cloud.unorm16().begin(), cloud.unorm16().end());
    sortedToGenerationOrder(cloud);
    for (uint64_t j = 1; j <= cloud.size(); j += 97) {
        const uint64_t k = reverseBits(j, 14);
        for (int a = 0; a < 3; ++a)
            ASSERT_EQ(cloud.unorm16()[3 * (k - 1) + a], sorted[3 * (j - 1) + a]);
    }
}

}  // namespace
}  // namespace mcvr
