#include <gtest/gtest.h>

#include "core/sampling/radical_inverse.h"

namespace mcvr {
namespace {

TEST(RadicalInverse, TablesMatchDigitByDigit) {
    for (uint64_t k : {0ull, 1ull, 2ull, 3ull, 26ull, 2186ull, 2187ull, 2188ull, 123456789ull,
                       (1ull << 32) - 1, (1ull << 40) + 12345}) {
        EXPECT_NEAR(radicalInverse3(k), radicalInverse(k, 3), 1e-15) << k;
        EXPECT_NEAR(radicalInverse5(k), radicalInverse(k, 5), 1e-15) << k;
        EXPECT_NEAR(radicalInverse2(k), radicalInverse(k, 2), 1e-15) << k;
    }
    EXPECT_DOUBLE_EQ(radicalInverse3(1), 1.0 / 3);
    EXPECT_DOUBLE_EQ(radicalInverse3(3), 1.0 / 9);
    EXPECT_DOUBLE_EQ(radicalInverse5(7), 2.0 / 5 + 1.0 / 25);
}

TEST(RadicalInverse, ReverseBitsIsAnInvolutionAndSortsH2) {
    const int m = 10;
    std::vector<bool> seen(1u << m, false);
    for (uint64_t k = 0; k < (1u << m); ++k) {
        const uint64_t j = reverseBits(k, m);
        EXPECT_EQ(reverseBits(j, m), k);
        // H2(k) = j / 2^m: the sorted H2 values are 0, 1/2^m, ..., each once.
        EXPECT_DOUBLE_EQ(radicalInverse2(k), double(j) / (1u << m));
        EXPECT_FALSE(seen[j]);
        seen[j] = true;
    }
}

}  // namespace
}  // namespace mcvr
