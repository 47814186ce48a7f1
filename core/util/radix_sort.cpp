#include "core/util/radix_sort.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstddef>
#include <utility>

namespace mcvr {

namespace {

constexpr int kDigitBits = 11;
constexpr size_t kBuckets = size_t(1) << kDigitBits;
constexpr uint64_t kDigitMask = kBuckets - 1;
constexpr int kMaxDigits = (64 + kDigitBits - 1) / kDigitBits;
/// Below this a comparison sort wins: the histograms cost more than the keys.
constexpr size_t kRadixMinimum = 512;

}  // namespace

void radixSort(std::vector<uint64_t>& keys, int bits) {
    assert(bits >= 0 && bits <= 64);
    const size_t n = keys.size();
    const int digits = (bits + kDigitBits - 1) / kDigitBits;
    if (n < kRadixMinimum || digits == 0) {
        std::sort(keys.begin(), keys.end());
        return;
    }
    std::array<std::array<uint32_t, kBuckets>, kMaxDigits> counts{};
    for (const uint64_t key : keys) {
        assert(bits == 64 || key >> bits == 0);
        for (int d = 0; d < digits; ++d)
            ++counts[size_t(d)][(key >> (d * kDigitBits)) & kDigitMask];
    }
    // A scratch buffer per thread, kept: the chunks of one cloud are of one
    // size, so after the first chunk no sort touches fresh pages.
    thread_local std::vector<uint64_t> scratch;
    scratch.resize(n);
    for (int d = 0; d < digits; ++d) {
        auto& count = counts[size_t(d)];
        // A digit that is the same in every key leaves the order as it is.
        if (std::find(count.begin(), count.end(), uint32_t(n)) != count.end()) continue;
        uint32_t offset = 0;
        for (uint32_t& c : count) offset += std::exchange(c, offset);
        const int shift = d * kDigitBits;
        for (const uint64_t key : keys) scratch[count[(key >> shift) & kDigitMask]++] = key;
        keys.swap(scratch);
    }
}

}  // namespace mcvr
