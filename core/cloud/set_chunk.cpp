#include "core/cloud/set_chunk.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

#include <immintrin.h>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/gap_coder.h"
#include "core/cloud/sample_attribute.h"
#include "core/sampling/counter_rng_x8.h"
#include "core/util/cpu_features.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/radix_sort.h"

namespace mcvr {
namespace {

size_t attributeBytesPerSample(const CloudHeader& header) {
    size_t bytes = 0;
    for (const auto& name : header.attributes) bytes += static_cast<size_t>(attributeBytes(name));
    return bytes;
}

// The mean gap of `count` codes spread evenly over the grid: where the
// adaptive Rice parameter starts, so that the first gap costs few bits.
uint64_t initialMean(const PositionGrid& grid, uint32_t count) {
    return grid.codeLimit() / (uint64_t(count) + 1);
}

uint64_t codeOf(const PositionGrid& grid, const PointCloud& cloud, uint64_t k) {
    return cloud.header().positions == PositionEncoding::UNorm16
               ? grid.codeOf(&cloud.unorm16()[size_t(3 * k)])
               : grid.codeOf(&cloud.float32()[size_t(3 * k)]);
}

// Sample indices [0, count) ordered by (code, index): the curve order, ties
// in generation order so that attributes are stored deterministically.
std::vector<uint32_t> curveOrder(const std::vector<uint64_t>& codes, int codeBits) {
    const size_t n = codes.size();
    std::vector<uint32_t> order(n);
    const int indexBits = n <= 1 ? 0 : int(std::bit_width(n - 1));
    if (codeBits + indexBits <= 64) {
        // One key per sample: sorting plain integers is several times faster.
        std::vector<uint64_t> keys(n);
        for (size_t i = 0; i < n; ++i) keys[i] = codes[i] << indexBits | i;
        radixSort(keys, codeBits + indexBits);
        const uint64_t mask = (uint64_t(1) << indexBits) - 1;
        for (size_t i = 0; i < n; ++i) order[i] = uint32_t(keys[i] & mask);
    } else {
        for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
        std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
            return codes[a] != codes[b] ? codes[a] < codes[b] : a < b;
        });
    }
    return order;
}

std::vector<uint64_t> chunkCodes(const PositionGrid& grid, const PointCloud& cloud, uint64_t first,
                                 uint32_t count) {
    std::vector<uint64_t> codes(count);
    for (uint32_t i = 0; i < count; ++i) codes[i] = codeOf(grid, cloud, first + i);
    return codes;
}

void writeGaps(const PositionGrid& grid, const std::vector<uint64_t>& sorted,
               std::vector<uint8_t>& out) {
    GapWriter writer(out, initialMean(grid, uint32_t(sorted.size())));
    uint64_t previous = 0;
    for (const uint64_t code : sorted) {
        writer.put(code - previous);
        previous = code;
    }
    writer.finish();
}

// Cell coordinates of a code through the grid's table decoder.
struct TableCells {
    const PositionGrid& grid;
    std::array<uint32_t, 3> operator()(uint64_t code) const { return grid.cellOf(code); }
};

// The same with BMI2's parallel bit extract: three instructions.
struct PextCells {
    __attribute__((target("bmi2"))) std::array<uint32_t, 3> operator()(uint64_t code) const {
        return {uint32_t(_pext_u64(code, 0x1249249249249249ull)),
                uint32_t(_pext_u64(code, 0x2492492492492492ull)),
                uint32_t(_pext_u64(code, 0x4924924924924924ull))};
    }
};

// Zen 1 and 2 run pext in microcode, slower than the table.
bool fastPext() {
    static const bool fast = __builtin_cpu_supports("bmi2") && !__builtin_cpu_is("znver1") &&
                             !__builtin_cpu_is("znver2");
    return fast;
}

// Gaps decoded at a time: whole blocks, a few kilobytes.
constexpr int kPiece = 16 * kGapBlock;

// The decoding loop over n samples (whole gap blocks but for the chunk's
// last): a piece of gaps, then their codes, cells and positions. Records in
// `state` a code that falls outside the grid.
template <typename Stored, typename Cells>
[[gnu::always_inline]] inline void decodePositions(const PositionGrid& grid, const Cells& cells,
                                                   SetDecodeState& state, uint32_t n, Stored* out) {
    uint64_t gaps[kPiece];
    uint32_t jitters[kPiece];
    uint64_t code = state.code, outside = 0;
    const uint64_t outsideBits = grid.outsideBits();
    // Float32 grids may end inside a power of two: check their cells.
    const bool checkCells = !std::is_same_v<Stored, uint16_t>;
    bool bad = false;
    for (uint32_t b = 0; b < n; b += kPiece) {
        const int m = int(std::min<uint32_t>(kPiece, n - b));
        state.reader.blocks(gaps, m);
        state.jitter.fill(state.slot + b, m, jitters);
        for (int i = 0; i < m; ++i, out += 3) {
            code += gaps[i];
            bad |= code < gaps[i];  // wrapped past 2^64
            outside |= code & outsideBits;
            const auto cell = cells(code);
            if (checkCells) bad |= !grid.contains(cell);
            grid.place(cell, jitters[i], out);
        }
    }
    state.code = code;
    state.slot += n;
    state.bad |= bad || outside != 0;
}

__attribute__((target("bmi2"))) void decodeUnormPext(const PositionGrid& grid,
                                                     SetDecodeState& state, uint32_t n,
                                                     uint16_t* out) {
    decodePositions(grid, PextCells{}, state, n, out);
}

// The unorm16 loop with AVX-512 (F, BW, VL), eight samples at a time:
// codes as running sums of eight gaps, then the cells by the magic-bit
// compaction of each axis into words 0, 1, 2 of each sample's quadword,
// the jitter bytes spread to the same words, and positions by per-word
// shifts, so that the three axes take one instruction each step; one word
// permutation packs the 24 coordinates of eight samples for one masked
// store. It writes the positions place() writes.
struct UnormVectorGrid {
    // Word 4 i + a (a < 3) of each: the shift of axis a (0 for word 4 i + 3).
    __m512i cellShift, sliceRight, sliceLeft, half;
};

#define MCVR_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl")))

// GCC 12 warns that its AVX-512 intrinsics read the undefined vector they
// start from (maybe-uninitialized), which the instructions never do.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// (x | x >> bits) & mask, in one ternary-logic operation (0xA8).
MCVR_AVX512 inline __m512i step(__m512i x, unsigned bits, uint64_t mask) {
    return _mm512_ternarylogic_epi64(x, _mm512_srli_epi64(x, bits),
                                     _mm512_set1_epi64(int64_t(mask)), 0xA8);
}

MCVR_AVX512 inline __m512i compactAxis(__m512i c) {
    // Unorm16 grids have at most 16 bits an axis, so four steps suffice.
    __m512i x = _mm512_and_si512(c, _mm512_set1_epi64(0x1249249249249249ll));
    x = step(x, 2, 0x10c30c30c30c30c3ull);
    x = step(x, 4, 0x100f00f00f00f00full);
    x = step(x, 8, 0x1f0000ff0000ffull);
    return step(x, 16, 0xffffull);
}

// The running sums of eight lanes, in three shifted adds.
MCVR_AVX512 inline __m512i prefixSum(__m512i x) {
    const __m512i zero = _mm512_setzero_si512();
    x = _mm512_add_epi64(x, _mm512_alignr_epi64(x, zero, 7));
    x = _mm512_add_epi64(x, _mm512_alignr_epi64(x, zero, 6));
    return _mm512_add_epi64(x, _mm512_alignr_epi64(x, zero, 4));
}

// Per word 4 i + a of a quadword-per-sample vector, axis a's value of `perAxis`.
MCVR_AVX512 inline __m512i perWord(const std::array<int, 3>& perAxis) {
    return _mm512_set1_epi64(int64_t(uint64_t(uint16_t(perAxis[0])) |
                                     uint64_t(uint16_t(perAxis[1])) << 16 |
                                     uint64_t(uint16_t(perAxis[2])) << 32));
}

MCVR_AVX512 UnormVectorGrid unormVectorGrid(const PositionGrid& grid) {
    std::array<int, 3> shift{}, right{}, left{}, half{};
    for (size_t a = 0; a < 3; ++a) {
        const int s = int(grid.unormShifts()[a]);
        shift[a] = s;
        right[a] = s < 8 ? 8 - s : 0;
        left[a] = s > 8 ? s - 8 : 0;
        half[a] = s > 8 ? 1 << (s - 9) : 0;
    }
    return {perWord(shift), perWord(right), perWord(left), perWord(half)};
}

// The codes of a group of eight samples, running sums of their gaps after
// the last code before them, with the checks of decodePositions.
struct CodeRun {
    __m512i code, outside, outsideBits;
    __mmask8 wrapped;
};

MCVR_AVX512 inline __m512i nextCodes(CodeRun& run, __m512i gap) {
    const __m512i c = _mm512_add_epi64(run.code, prefixSum(gap));
    run.wrapped |= _mm512_cmplt_epu64_mask(c, gap);  // wrapped past 2^64
    run.outside = _mm512_ternarylogic_epi64(run.outside, c, run.outsideBits, 0xF8);  // |= c & bits
    run.code = _mm512_permutexvar_epi64(_mm512_set1_epi64(7), c);
    return c;
}

// Cells x, y, z << their shifts in words 0, 1, 2 by magic-bit compaction
// (0xFE: a three-way or).
MCVR_AVX512 inline __m512i compactedCells(__m512i c, const UnormVectorGrid& g) {
    const __m512i cells = _mm512_ternarylogic_epi64(
        compactAxis(c), _mm512_slli_epi64(compactAxis(_mm512_srli_epi64(c, 1)), 16),
        _mm512_slli_epi64(compactAxis(_mm512_srli_epi64(c, 2)), 32), 0xFE);
    return _mm512_sllv_epi16(cells, g.cellShift);
}

// The vectors that place positions of eight samples in the output order.
struct PlaceVectors {
    __m512i interleave, spreadJitter;
};

// Word 3 i + a of the output is word 4 i + a of the positions.
alignas(64) constexpr int16_t kInterleave[32] = {0,  1,  2,  4,  5,  6,  8,  9,  10, 12, 13,
                                                 14, 16, 17, 18, 20, 21, 22, 24, 25, 26, 28,
                                                 29, 30, 0,  0,  0,  0,  0,  0,  0,  0};
// Byte a of each sample's 32 jitter bits to the low byte of word a.
alignas(64) constexpr int8_t kSpreadJitter[64] = {
    0,  -1, 1,  -1, 2,  -1, -1, -1, 8,  -1, 9,  -1, 10, -1, -1, -1, 16, -1, 17, -1, 18, -1,
    -1, -1, 24, -1, 25, -1, 26, -1, -1, -1, 32, -1, 33, -1, 34, -1, -1, -1, 40, -1, 41, -1,
    42, -1, -1, -1, 48, -1, 49, -1, 50, -1, -1, -1, 56, -1, 57, -1, 58, -1, -1, -1};

MCVR_AVX512 PlaceVectors placeVectors() {
    return {_mm512_load_si512(kInterleave), _mm512_load_si512(kSpreadJitter)};
}

// The positions of `lanes` samples from their shifted cells and jitter
// bits, stored at out: a whole vector while `left` samples (from this
// group on) go on past its last eight words, which the next group
// overwrites, the rest masked.
MCVR_AVX512 inline void storePositions(__m512i cells, const uint32_t* jitters,
                                       const UnormVectorGrid& g, const PlaceVectors& v, int lanes,
                                       uint32_t left, uint16_t* out) {
    const __m512i j = _mm512_shuffle_epi8(
        _mm512_cvtepu32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(jitters))),
        v.spreadJitter);
    const __m512i slice = _mm512_sllv_epi16(_mm512_srlv_epi16(j, g.sliceRight), g.sliceLeft);
    const __m512i words = _mm512_permutexvar_epi16(
        v.interleave, _mm512_ternarylogic_epi64(cells, slice, g.half, 0xFE));
    if (left >= 11) [[likely]]
        _mm512_storeu_si512(out, words);
    else
        _mm512_mask_storeu_epi16(out, __mmask32((1u << (3 * lanes)) - 1), words);
}

// The next piece's gaps (zero past m, so that lanes past m repeat the last
// code) and jitter bits.
void nextPiece(SetDecodeState& state, uint32_t b, int m, uint64_t* gaps, uint32_t* jitters) {
    state.reader.blocks(gaps, m);
    state.jitter.fill(state.slot + b, m, jitters);
    std::fill(gaps + m, gaps + (m + 7) / 8 * 8, uint64_t(0));
}

MCVR_AVX512 void finishRun(SetDecodeState& state, const CodeRun& run, uint32_t n) {
    state.code = uint64_t(_mm_cvtsi128_si64(_mm512_castsi512_si128(run.code)));
    state.slot += n;
    state.bad |= run.wrapped != 0 || _mm512_test_epi64_mask(run.outside, run.outside) != 0;
}

// The decoding loop over n samples, whole vectors of codes and positions,
// with `cells` (cells x, y, z << their shifts in words 0, 1, 2 of each
// code's quadword) the one step the two forms differ in. They flatten it,
// so that their own cells step is inlined with their instruction set.
template <typename Cells>
MCVR_AVX512 inline void decodeUnorm(const PositionGrid& grid, const Cells& cells,
                                    SetDecodeState& state, uint32_t n, uint16_t* out) {
    const UnormVectorGrid g = unormVectorGrid(grid);
    const PlaceVectors v = placeVectors();
    uint64_t gaps[kPiece];
    uint32_t jitters[kPiece];
    CodeRun run{_mm512_set1_epi64(int64_t(state.code)), _mm512_setzero_si512(),
                _mm512_set1_epi64(int64_t(grid.outsideBits())), 0};
    for (uint32_t b = 0; b < n; b += kPiece) {
        const int m = int(std::min<uint32_t>(kPiece, n - b));
        nextPiece(state, b, m, gaps, jitters);
        for (int i = 0; i < m; i += 8, out += 24) {
            const __m512i c = nextCodes(run, _mm512_loadu_si512(gaps + i));
            storePositions(cells(c, g), jitters + i, g, v, std::min(8, m - i), n - b - uint32_t(i),
                           out);
        }
        out -= 24 * ((m + 7) / 8) - 3 * m;
    }
    finishRun(state, run, n);
}

struct CompactedCells {
    MCVR_AVX512 __m512i operator()(__m512i c, const UnormVectorGrid& g) const {
        return compactedCells(c, g);
    }
};

__attribute__((flatten)) MCVR_AVX512 void decodeUnormAvx512(const PositionGrid& grid,
                                                            SetDecodeState& state, uint32_t n,
                                                            uint16_t* out) {
    decodeUnorm(grid, CompactedCells{}, state, n, out);
}

// The same with VBMI, whose byte permutes decode the cells by tables: one
// multishift puts the code's 6-bit pieces (two levels of the three axes)
// in the bytes of each sample's quadword, a 64-entry table a byte permute
// reads gives each piece's two bits of an axis, and two multiply-adds
// join the eight pairs of bits. It takes a third of the shifts and
// ternary-logic operations of the compaction.
struct TableCellVectors {
    __m512i pieces, tables[3], pairs, quads;
};

#define MCVR_AVX512_VBMI __attribute__((target("avx512f,avx512bw,avx512vl,avx512vbmi")))

// Bit offsets 0, 6, .., 42 of the pieces; the multipliers that join pairs
// and quadruples of pieces' bits; and per axis the table of a piece's two
// bits (bits a and 3 + a).
alignas(64) constexpr uint8_t kPieceOffsets[64] = {
    0,  6,  12, 18, 24, 30, 36, 42, 0,  6,  12, 18, 24, 30, 36, 42, 0,  6,  12, 18, 24, 30,
    36, 42, 0,  6,  12, 18, 24, 30, 36, 42, 0,  6,  12, 18, 24, 30, 36, 42, 0,  6,  12, 18,
    24, 30, 36, 42, 0,  6,  12, 18, 24, 30, 36, 42, 0,  6,  12, 18, 24, 30, 36, 42};

constexpr std::array<uint8_t, 64> pieceBits(int a) {
    std::array<uint8_t, 64> t{};
    for (int p = 0; p < 64; ++p) t[size_t(p)] = uint8_t((p >> a & 1) | (p >> (3 + a) & 1) << 1);
    return t;
}
alignas(64) constexpr std::array<uint8_t, 64> kPieceBits[3] = {pieceBits(0), pieceBits(1),
                                                               pieceBits(2)};

MCVR_AVX512_VBMI TableCellVectors tableCellVectors() {
    TableCellVectors t;
    t.pieces = _mm512_load_si512(kPieceOffsets);
    t.pairs = _mm512_set1_epi16(0x0401);      // bytes 1, 4
    t.quads = _mm512_set1_epi32(0x00100001);  // words 1, 16
    for (int a = 0; a < 3; ++a) t.tables[a] = _mm512_load_si512(kPieceBits[a].data());
    return t;
}

// Axis a's cell as two 32-bit halves: its low byte in the low half, its
// high byte in the high half.
MCVR_AVX512_VBMI inline __m512i tableAxis(__m512i pieces, const TableCellVectors& t, int a) {
    const __m512i bits = _mm512_permutexvar_epi8(pieces, t.tables[a]);
    return _mm512_madd_epi16(_mm512_maddubs_epi16(bits, t.pairs), t.quads);
}

// Cells x, y, z << their shifts in words 0, 1, 2.
MCVR_AVX512_VBMI inline __m512i tableCells(__m512i c, const TableCellVectors& t,
                                           const UnormVectorGrid& g) {
    const __m512i pieces = _mm512_multishift_epi64_epi8(t.pieces, c);
    const __m512i x = tableAxis(pieces, t, 0), y = tableAxis(pieces, t, 1);
    const __m512i z = tableAxis(pieces, t, 2);
    // Each half into its word: (a | b) & mask (0xA8).
    const __m512i xw =
        _mm512_ternarylogic_epi64(x, _mm512_srli_epi64(x, 24), _mm512_set1_epi64(0xFFFF), 0xA8);
    const __m512i yw = _mm512_ternarylogic_epi64(_mm512_slli_epi64(y, 16), _mm512_srli_epi64(y, 8),
                                                 _mm512_set1_epi64(0xFFFF0000ll), 0xA8);
    const __m512i zw = _mm512_ternarylogic_epi64(_mm512_slli_epi64(z, 32), _mm512_slli_epi64(z, 8),
                                                 _mm512_set1_epi64(0xFFFF00000000ll), 0xA8);
    return _mm512_sllv_epi16(_mm512_ternarylogic_epi64(xw, yw, zw, 0xFE), g.cellShift);
}

struct PermutedCells {
    TableCellVectors t;
    MCVR_AVX512_VBMI __m512i operator()(__m512i c, const UnormVectorGrid& g) const {
        return tableCells(c, t, g);
    }
};

__attribute__((flatten)) MCVR_AVX512_VBMI void decodeUnormVbmi(const PositionGrid& grid,
                                                               SetDecodeState& state, uint32_t n,
                                                               uint16_t* out) {
    decodeUnorm(grid, PermutedCells{tableCellVectors()}, state, n, out);
}

#undef MCVR_AVX512_VBMI

// Slots from an even `first` on: the hash of counter k holds slots 2k (low
// half) and 2k + 1 (high half), so the hashes of eight consecutive
// counters, stored as they are, are the jitter of 16 consecutive slots.
MCVR_TARGET_AVX512DQ void fillAvx512(uint64_t counter0, uint64_t first, int n, uint32_t* out) {
    constexpr uint64_t step = CounterRng::kStreams * CounterRng::kGolden;
    __m512i counter = _mm512_add_epi64(
        _mm512_set1_epi64(int64_t(counter0 + (first >> 1) * step)),
        _mm512_mullo_epi64(_mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0), _mm512_set1_epi64(step)));
    const __m512i advance = _mm512_set1_epi64(int64_t(8 * step));
    for (int i = 0; i < n; i += 16) {
        const int lanes = std::min(16, n - i);
        _mm512_mask_storeu_epi32(out + i, __mmask16((1u << lanes) - 1), mixX8(counter));
        counter = _mm512_add_epi64(counter, advance);
    }
}

#pragma GCC diagnostic pop
#undef MCVR_AVX512

template <typename Stored>
void decodeAny(const PositionGrid& grid, SetDecodeState& state, uint32_t n, Stored* out,
               SetDecodeForm form) {
    if constexpr (std::is_same_v<Stored, uint16_t>) {
        if (form <= SetDecodeForm::Avx512Vbmi && hasAvx512Vbmi2()) {
            decodeUnormVbmi(grid, state, n, out);
            return clearUpperVectorState();
        }
        if (form <= SetDecodeForm::Avx512 && hasAvx512()) {
            decodeUnormAvx512(grid, state, n, out);
            return clearUpperVectorState();
        }
        if (form <= SetDecodeForm::Pext && fastPext()) return decodeUnormPext(grid, state, n, out);
    }
    decodePositions(grid, TableCells{grid}, state, n, out);
}

}  // namespace

CellJitter::CellJitter(uint64_t seed)
    : rng_(seed ^ kCellJitterKey), counter0_(rng_.counter(0, 0)) {}

void CellJitter::fill(uint64_t first, int n, uint32_t* out) const {
    // Chunks start at even samples but for odd chunk sizes.
    if ((first & 1) == 0 && hasAvx512Vbmi2()) {
        fillAvx512(counter0_, first, n, out);
        return clearUpperVectorState();
    }
    fillScalar(first, n, out);
}

void CellJitter::fillScalar(uint64_t first, int n, uint32_t* out) const {
    uint64_t bits = rng_.bits(first >> 1, 0);
    for (int i = 0; i < n; ++i) {
        const uint64_t g = first + uint64_t(i);
        if ((g & 1) == 0) bits = rng_.bits(g >> 1, 0);
        out[i] = uint32_t(bits >> (32 * (g & 1)));
    }
}

void useSetCoding(CloudHeader& header, double precision) {
    header.chunkCoding = ChunkCoding::Set;
    header.precision = precision;
    header.formatVersion = std::max(header.formatVersion, 2);
    if (header.positions == PositionEncoding::UNorm16)
        header.frame = cellFrame(header.frame, precision);
}

size_t minSetPayloadBytes(const CloudHeader& header, uint32_t count) {
    return 4 + attributeBytesPerSample(header) * count;
}

size_t maxSetPayloadBytes(const CloudHeader& header, uint32_t count) {
    // An escaped gap (32 zeros, 6 length bits, at most 63 value bits) and
    // a 7-bit k for every block.
    constexpr size_t kWorstGapBits = kRiceEscape + 6 + 63;
    const size_t blocks = (size_t(count) + kGapBlock - 1) / kGapBlock;
    return minSetPayloadBytes(header, count) + (kWorstGapBits * count + 7 * blocks + 7) / 8;
}

double uniformSetBytesPerSample(const CloudHeader& header) {
    const uint32_t n = header.chunkSamples;
    double cells = 1.0;
    for (int a = 0; a < 3; ++a)
        cells *= double(header.volume.dims[size_t(a)] + 2) / header.precision;
    const double gapBits = std::log2(std::max(cells / double(n), 1.0)) + 2.0;
    return (double(minSetPayloadBytes(header, n)) + gapBits * n / 8.0) / double(n);
}

void encodeSetPayload(const CloudHeader& header, const PositionGrid& grid, const PointCloud& cloud,
                      uint64_t first, uint32_t count, std::vector<uint8_t>& out) {
    std::vector<uint64_t> codes = chunkCodes(grid, cloud, first, count);
    std::vector<uint32_t> order;
    if (!header.attributes.empty()) {
        order = curveOrder(codes, 3 * grid.axisBits());
        std::vector<uint64_t> sorted(count);
        for (uint32_t i = 0; i < count; ++i) sorted[i] = codes[order[i]];
        codes = std::move(sorted);
    } else {
        radixSort(codes, 3 * grid.axisBits());
    }
    const size_t lengthAt = out.size();
    out.resize(lengthAt + 4);
    writeGaps(grid, codes, out);
    const size_t streamBytes = out.size() - lengthAt - 4;
    assert(streamBytes <= UINT32_MAX);
    storeLE32(&out[lengthAt], static_cast<uint32_t>(streamBytes));
    for (size_t a = 0; a < cloud.attributeCount(); ++a) {
        const size_t stride = static_cast<size_t>(cloud.attributeStride(a));
        const uint8_t* bytes = cloud.attribute(a).data() + first * stride;
        const size_t at = out.size();
        out.resize(at + stride * count);
        for (uint32_t i = 0; i < count; ++i)
            std::memcpy(&out[at + i * stride], bytes + size_t(order[i]) * stride, stride);
    }
}

SetPositionReader::SetPositionReader(const CloudHeader& header, const PositionGrid& grid,
                                     std::span<const uint8_t> payload, uint32_t count,
                                     uint64_t chunkIndex)
    : grid_(grid),
      count_(count),
      state_{GapReader(streamOf(header, payload, count), initialMean(grid, count)),
             CellJitter(header.seed), firstSampleOfChunk(header, chunkIndex)} {
    streamBytes_ = loadLE32(payload.data());
    attributes_ = payload.subspan(4 + streamBytes_);
}

std::span<const uint8_t> SetPositionReader::streamOf(const CloudHeader& header,
                                                     std::span<const uint8_t> payload,
                                                     uint32_t count) {
    if (payload.size() < 4)
        throw CloudError("set-coded payload of " + std::to_string(payload.size()) +
                         " bytes has no stream length");
    const size_t streamBytes = loadLE32(payload.data());
    const size_t attributes = attributeBytesPerSample(header) * count;
    if (payload.size() != 4 + streamBytes + attributes)
        throw CloudError("set-coded payload of " + std::to_string(payload.size()) +
                         " bytes does not hold its position stream of " +
                         std::to_string(streamBytes) + " bytes and " + std::to_string(attributes) +
                         " attribute bytes");
    return payload.subspan(4, streamBytes);
}

template <typename Stored>
uint32_t SetPositionReader::readAny(Stored* out, uint32_t n) {
    const uint32_t left = count_ - read_;
    // Whole gap blocks, so that the next call starts at a block.
    const uint32_t m = n >= left ? left : n / kGapBlock * kGapBlock;
    assert(m > 0 || left == 0);
    decodeAny(grid_, state_, m, out, form_);
    read_ += m;
    return m;
}

uint32_t SetPositionReader::read(uint16_t* out, uint32_t n) {
    return readAny(out, n);
}

uint32_t SetPositionReader::read(float* out, uint32_t n) {
    return readAny(out, n);
}

void SetPositionReader::finish() const {
    if (read_ != count_)
        throw CloudError("set-coded positions read " + std::to_string(read_) + " of " +
                         std::to_string(count_) + " samples");
    if (state_.bad || state_.code >= grid_.codeLimit())
        throw CloudError("set-coded positions fall outside the grid of cells");
    if (!state_.reader.finish())
        throw CloudError("the position stream does not end after its " + std::to_string(count_) +
                         " samples at its length of " + std::to_string(streamBytes_) + " bytes");
}

void decodeSetPayload(const CloudHeader& header, const PositionGrid& grid,
                      std::span<const uint8_t> payload, uint32_t count, uint64_t chunkIndex,
                      DecodedChunk& out) {
    SetPositionReader reader(header, grid, payload, count, chunkIndex);
    out.count = count;
    out.encoding = header.positions;
    // Every position is overwritten, so storage of the right size is kept as it is.
    if (header.positions == PositionEncoding::UNorm16) {
        out.float32.clear();
        out.unorm16.resize(3 * size_t(count));
        reader.read(out.unorm16.data(), count);
    } else {
        out.unorm16.clear();
        out.float32.resize(3 * size_t(count));
        reader.read(out.float32.data(), count);
    }
    reader.finish();
    out.attributes.resize(header.attributes.size());
    const uint8_t* p = reader.attributes().data();
    for (size_t a = 0; a < header.attributes.size(); ++a) {
        const size_t bytes = size_t(attributeBytes(header.attributes[a])) * count;
        out.attributes[a].assign(p, p + bytes);
        p += bytes;
    }
}

void snapToCells(PointCloud& cloud) {
    const CloudHeader& header = cloud.header();
    if (header.chunkCoding != ChunkCoding::Set)
        throw CloudError("snapToCells needs a set-coded cloud; this one stores " +
                         codingName(header.chunkCoding) + " chunks");
    const PositionGrid grid(header);
    const CellJitter jitter(header.seed);
    parallelFor(0, int64_t(chunkCount(header)), 1, [&](int, int64_t begin, int64_t end) {
        for (int64_t c = begin; c < end; ++c) {
            const uint64_t first = firstSampleOfChunk(header, uint64_t(c));
            const uint32_t count = chunkSampleCount(header, uint64_t(c));
            const std::vector<uint64_t> codes = chunkCodes(grid, cloud, first, count);
            const std::vector<uint32_t> order = curveOrder(codes, 3 * grid.axisBits());
            for (uint32_t rank = 0; rank < count; ++rank) {
                const uint64_t k = first + order[rank];
                const auto cell = grid.cellOf(codes[order[rank]]);
                const uint32_t bits = jitter.at(first + rank);
                if (header.positions == PositionEncoding::UNorm16)
                    grid.place(cell, bits, &cloud.unorm16()[size_t(3 * k)]);
                else
                    grid.place(cell, bits, &cloud.float32()[size_t(3 * k)]);
            }
        }
    });
}

}  // namespace mcvr
