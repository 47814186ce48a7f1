#pragma once
// Sorting of integer keys of a known width, for the set coding of chunks: a
// least-significant-digit radix sort, one counting pass for all digits and
// one scatter pass per 11 bits of key. A chunk's 64K keys of 33 to 50 bits
// take three to five passes over data that stays in the cache, where a
// comparison sort takes sixteen rounds of unpredictable branches.

#include <cstdint>
#include <vector>

namespace mcvr {

/// Sorts `keys` ascending. Every key must be below 2^bits (0 <= bits <= 64);
/// the result is that of std::sort.
void radixSort(std::vector<uint64_t>& keys, int bits);

}  // namespace mcvr
