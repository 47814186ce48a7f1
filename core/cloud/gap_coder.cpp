#include "core/cloud/gap_coder.h"

#include <array>
#include <bit>
#include <cstring>
#include <utility>

#include <immintrin.h>

#include "core/util/cpu_features.h"

namespace mcvr {
namespace {

#define MCVR_WIDE                                                                    \
    __attribute__((                                                                  \
        target("avx512f,avx512bw,avx512vl,avx512dq,avx512vbmi,avx512vbmi2,bmi,bmi2," \
               "popcnt")))

// GCC 12 warns that its AVX-512 intrinsics read the undefined vector they
// start from (maybe-uninitialized, uninitialized), which the instructions
// never do.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

// Without escapes the unary codes of a block take at most 32 bits each.
constexpr int kMaxUnaryWords = kGapBlock * kRiceEscape / 64;

// The indices of the one bits of `bits` plus `offset`, lowest first, as
// 16-bit lanes: the first 32 of them.
MCVR_WIDE inline __m512i oneBitIndices(uint64_t bits, int offset) {
    const __m512i byteIndex = _mm512_set_epi8(
        63, 62, 61, 60, 59, 58, 57, 56, 55, 54, 53, 52, 51, 50, 49, 48, 47, 46, 45, 44, 43, 42, 41,
        40, 39, 38, 37, 36, 35, 34, 33, 32, 31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18,
        17, 16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    const __m512i ones = _mm512_maskz_compress_epi8(bits, byteIndex);
    return _mm512_add_epi16(_mm512_cvtepu8_epi16(_mm512_castsi512_si256(ones)),
                            _mm512_set1_epi16(short(offset)));
}

// One past the block's last one bit in `bits`, after `found` ends before
// it, by deposit on the scalar side: the next block waits for it, not for
// the vector lanes.
MCVR_WIDE inline uint64_t lastEnd(uint64_t bits, int found) {
    return uint64_t(std::countr_zero(_pdep_u64(uint64_t(1) << (kGapBlock - 1 - found), bits))) + 1;
}

// The 64 bytes from byte `at` on, zero past `size`: a masked load touches
// no byte it leaves out, so the end of the stream needs no copy.
MCVR_WIDE inline __m512i bytesAt(const uint8_t* data, size_t size, uint64_t at) {
    if (at + 64 <= size) [[likely]]
        return _mm512_loadu_si512(data + at);
    if (at >= size) return _mm512_setzero_si512();
    const uint64_t left = size - at;
    const __mmask64 mask = left >= 64 ? ~__mmask64(0) : (__mmask64(1) << left) - 1;
    return _mm512_maskz_loadu_epi8(mask, data + at);
}

// The 64 stream bits from bit `bit` on.
MCVR_WIDE inline uint64_t bitsAt(const uint8_t* data, size_t size, uint64_t bit) {
    const uint64_t at = bit >> 3;
    uint64_t lo = 0, hi = 0;
    if (at + 16 <= size) [[likely]] {
        std::memcpy(&lo, data + at, 8);
        std::memcpy(&hi, data + at + 8, 8);
    } else {
        const __m128i v = _mm512_castsi512_si128(bytesAt(data, size, at));
        lo = uint64_t(_mm_cvtsi128_si64(v));
        hi = uint64_t(_mm_extract_epi64(v, 1));
    }
    // Two shifts of hi make shift 0 need no branch, which would be taken
    // at random one time in eight.
    const unsigned shift = unsigned(bit & 7);
    return lo >> shift | (hi << 1) << (63 - shift);
}

// Where each of the first kGapBlock unary codes from `start` ends (the bit
// of its one, counted from `start`), as 16-bit lanes; false when they do
// not end within kMaxUnaryWords words, which only an escape allows. The
// lanes stay in registers: each further word's ends are expanded into the
// lanes after those found.
MCVR_WIDE inline bool unaryEndsByWords(const uint8_t* data, size_t size, uint64_t start,
                                       __m512i& ends, uint64_t& unaryBits) {
    int found = 0;
    for (int word = 0; found < kGapBlock; ++word) {
        if (word == kMaxUnaryWords) return false;
        const uint64_t bits = bitsAt(data, size, start + 64 * uint64_t(word));
        const __m512i wide = oneBitIndices(bits, 64 * word);
        ends = found == 0 ? wide : _mm512_mask_expand_epi16(ends, ~__mmask32(0) << found, wide);
        const int count = std::popcount(bits);
        if (found + count >= kGapBlock) unaryBits = 64 * uint64_t(word) + lastEnd(bits, found);
        found += count;
    }
    return true;
}

// The same for the blocks whose codes end within two words, nearly all:
// both words at once, with no branch on how many ends the first holds.
MCVR_WIDE inline bool unaryEnds(const uint8_t* data, size_t size, uint64_t start, __m512i& ends,
                                uint64_t& unaryBits) {
    const uint64_t w0 = bitsAt(data, size, start), w1 = bitsAt(data, size, start + 64);
    const int c0 = std::popcount(w0);
    if (c0 + std::popcount(w1) < kGapBlock) [[unlikely]]
        return unaryEndsByWords(data, size, start, ends, unaryBits);
    // Whether the first word holds the block's last end varies from block
    // to block at random: selects, not branches. The lanes from c0 on (none
    // when c0 >= kGapBlock) take the second word's ends.
    const bool inFirst = c0 >= kGapBlock;
    const __mmask32 fromSecond = __mmask32(~uint64_t(0) << std::min(c0, kGapBlock));
    ends = _mm512_mask_expand_epi16(oneBitIndices(w0, 0), fromSecond, oneBitIndices(w1, 64));
    const uint64_t first = uint64_t(0) - uint64_t(inFirst);
    const int found = c0 & ~int(first);
    unaryBits = (64 & ~first) + lastEnd((w0 & first) | (w1 & ~first), found);
    return true;
}

// For each k, lane i's first remainder bit i k.
constexpr std::array<int32_t, 16> laneBits(int k) {
    std::array<int32_t, 16> bits{};
    for (int i = 0; i < 16; ++i) bits[size_t(i)] = i * k;
    return bits;
}
template <size_t... K>
constexpr std::array<std::array<int32_t, 16>, sizeof...(K)> laneBitTable(
    std::index_sequence<K...>) {
    return {laneBits(int(K))...};
}
alignas(64) constexpr auto kLaneBits = laneBitTable(std::make_index_sequence<kMaxRiceK + 1>());

// The 16 remainders of k bits from stream bit `bit` on, as 32-bit lanes:
// each lane gathers the four bytes its bits lie in by one byte permute
// (k <= 24 and a start within a byte keep them within four), then shifts.
MCVR_WIDE inline __m512i remainders16(const uint8_t* data, size_t size, uint64_t bit, int k) {
    const __m512i window = bytesAt(data, size, bit >> 3);
    const __m512i offset = _mm512_add_epi32(_mm512_set1_epi32(int(bit & 7)),
                                            _mm512_load_si512(kLaneBits[size_t(k)].data()));
    // The lane's first byte in each of its four bytes (a byte shuffle within
    // 128-bit lanes), plus 0, 1, 2, 3.
    const __m512i first = _mm512_shuffle_epi8(
        _mm512_srli_epi32(offset, 3), _mm512_set4_epi32(0x0C0C0C0C, 0x08080808, 0x04040404, 0));
    const __m512i index = _mm512_add_epi32(first, _mm512_set1_epi32(0x03020100));
    const __m512i bytes = _mm512_permutexvar_epi8(index, window);
    const __m512i shifted =
        _mm512_srlv_epi32(bytes, _mm512_and_si512(offset, _mm512_set1_epi32(7)));
    return _mm512_and_si512(shifted, _mm512_set1_epi32(int((uint32_t(1) << k) - 1)));
}

// Gaps (q << k) | r of 16 lanes, stored as 64-bit values.
MCVR_WIDE inline void storeGaps(__m256i quotients, __m512i remainders, int k, uint64_t* gaps) {
    const __m512i q = _mm512_cvtepu16_epi32(quotients);
    const __m512i g = _mm512_or_si512(_mm512_sll_epi32(q, _mm_cvtsi32_si128(k)), remainders);
    _mm512_storeu_si512(gaps, _mm512_cvtepu32_epi64(_mm512_castsi512_si256(g)));
    _mm512_storeu_si512(gaps + 8, _mm512_cvtepu32_epi64(_mm512_extracti64x4_epi64(g, 1)));
}

MCVR_WIDE bool wideBlock(const uint8_t* data, size_t size, uint64_t start, int k, uint64_t* gaps,
                         uint64_t& end) {
    __m512i ends;
    uint64_t unaryBits = 0;
    if (!unaryEnds(data, size, start, ends, unaryBits)) return false;
    // q_i = end_i - end_(i-1) - 1, with end_(-1) = -1.
    const __m512i previousLane =
        _mm512_set_epi16(30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14, 13, 12,
                         11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0, 0);
    const __m512i previous =
        _mm512_mask_permutexvar_epi16(_mm512_set1_epi16(-1), ~__mmask32(1), previousLane, ends);
    const __m512i quotients =
        _mm512_sub_epi16(_mm512_sub_epi16(ends, previous), _mm512_set1_epi16(1));
    if (_mm512_cmpge_epu16_mask(quotients, _mm512_set1_epi16(kRiceEscape)) != 0) return false;
    const uint64_t first = start + unaryBits;
    storeGaps(_mm512_castsi512_si256(quotients), remainders16(data, size, first, k), k, gaps);
    storeGaps(_mm512_extracti64x4_epi64(quotients, 1),
              remainders16(data, size, first + 16 * uint64_t(k), k), k, gaps + 16);
    end = first + uint64_t(kGapBlock * k);
    return true;
}

// Whole blocks, their k codes included, as GapReader reads them: stops
// before a block whose k is out of range or which has an escape.
MCVR_WIDE int wideBlocks(const uint8_t* data, size_t size, uint64_t& bit, int& k, uint64_t* gaps,
                         int blocks) {
    for (int b = 0; b < blocks; ++b, gaps += kGapBlock) {
        // The k code without a branch: k changes from block to block.
        // Masks rather than conditionals, which the compiler makes branches.
        const uint64_t code = bitsAt(data, size, bit);
        const int same = -int(code & 1), small = -int(code >> 1 & 1);
        const int stepped = k + 2 * int(code >> 2 & 1) - 1, coded = int(code >> 2 & 31);
        const int next = (k & same) | (~same & ((stepped & small) | (coded & ~small)));
        // 7, 1, 3, 1 bits for the codes ending 00, 1, 01.
        const int codeBits = int(0x1317u >> (4 * (code & 3)) & 15);
        uint64_t end = 0;
        if (next < 0 || next > kMaxRiceK ||
            !wideBlock(data, size, bit + uint64_t(codeBits), next, gaps, end))
            return b;
        bit = end;
        k = next;
    }
    return blocks;
}

#pragma GCC diagnostic pop
#undef MCVR_WIDE

}  // namespace

// A plain function around the vector one: a declaration with a target
// attribute would make C++ overloads of function versions.
int decodeWideBlocks(const uint8_t* data, size_t size, uint64_t& bit, int& k, uint64_t* gaps,
                     int blocks) {
    const int decoded = wideBlocks(data, size, bit, k, gaps, blocks);
    clearUpperVectorState();
    return decoded;
}

}  // namespace mcvr
