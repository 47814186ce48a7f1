// The radix sort of set-coded chunks gives std::sort's order for every key
// width, size and digit pattern the chunks produce, and for the edges.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "core/util/radix_sort.h"

namespace mcvr {
namespace {

std::vector<uint64_t> randomKeys(size_t n, int bits, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<uint64_t> keys(n);
    const uint64_t mask = bits == 64 ? ~uint64_t(0) : (uint64_t(1) << bits) - 1;
    for (auto& k : keys) k = rng() & mask;
    return keys;
}

void expectSortedLikeStdSort(std::vector<uint64_t> keys, int bits) {
    std::vector<uint64_t> expected = keys;
    std::sort(expected.begin(), expected.end());
    radixSort(keys, bits);
    EXPECT_EQ(keys, expected) << keys.size() << " keys of " << bits << " bits";
}

TEST(RadixSort, EqualsStdSortForEveryWidthAndSize) {
    for (const int bits : {1, 7, 11, 12, 22, 33, 36, 49, 63, 64})
        for (const size_t n :
             {size_t(0), size_t(1), size_t(511), size_t(512), size_t(4096), size_t(65536)})
            expectSortedLikeStdSort(randomKeys(n, bits, uint64_t(bits) * 1000 + n), bits);
}

TEST(RadixSort, KeysWithDuplicatesAndDigitsAllAlike) {
    // Many equal keys; a middle digit the same in every key (its pass is
    // skipped); keys already sorted and reversed.
    std::vector<uint64_t> dup = randomKeys(20000, 4, 3);
    expectSortedLikeStdSort(dup, 33);
    std::vector<uint64_t> sameMiddle = randomKeys(20000, 33, 4);
    for (auto& k : sameMiddle) k = (k & ~(uint64_t(0x7ff) << 11)) | (uint64_t(0x5a5) << 11);
    expectSortedLikeStdSort(sameMiddle, 33);
    std::vector<uint64_t> sorted = randomKeys(20000, 40, 5);
    std::sort(sorted.begin(), sorted.end());
    expectSortedLikeStdSort(sorted, 40);
    std::reverse(sorted.begin(), sorted.end());
    expectSortedLikeStdSort(sorted, 40);
    expectSortedLikeStdSort(std::vector<uint64_t>(5000, 42), 33);
}

}  // namespace
}  // namespace mcvr
