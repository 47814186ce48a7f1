// The block-adaptive Rice coder of set-coded chunks: exact round trips for
// every kind of gap sequence, a cost near the entropy of geometric gaps, and
// streams that are not what the writer writes are detected without reading
// out of bounds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/cloud/gap_coder.h"
#include "core/util/cpu_features.h"

namespace mcvr {
namespace {

std::vector<uint8_t> encode(const std::vector<uint64_t>& gaps, uint64_t mean) {
    std::vector<uint8_t> out;
    GapWriter writer(out, mean);
    for (uint64_t g : gaps) writer.put(g);
    writer.finish();
    return out;
}

// Decodes `count` gaps; `ended` says whether the stream ended exactly there.
std::vector<uint64_t> decode(std::span<const uint8_t> bytes, size_t count, uint64_t mean,
                             bool* ended, bool wide = hasAvx512Vbmi2()) {
    GapReader reader(bytes, mean, wide);
    std::vector<uint64_t> gaps(count);
    // Pieces of several blocks, and a last piece of any length.
    constexpr size_t kPiece = 5 * kGapBlock;
    for (size_t b = 0; b < count; b += kPiece)
        reader.blocks(&gaps[b], int(std::min<size_t>(kPiece, count - b)));
    *ended = reader.finish();
    return gaps;
}

void expectRoundTrip(const std::vector<uint64_t>& gaps, uint64_t mean, const char* what) {
    const std::vector<uint8_t> bytes = encode(gaps, mean);
    bool ended = false;
    EXPECT_EQ(decode(bytes, gaps.size(), mean, &ended), gaps) << what;
    EXPECT_TRUE(ended) << what;
}

TEST(GapCoder, RoundTripsEveryKindOfGap) {
    std::mt19937_64 rng(11);
    expectRoundTrip({}, 100, "no gaps");
    expectRoundTrip({0}, 0, "one zero");
    expectRoundTrip(std::vector<uint64_t>(1000, 0), 1 << 20, "duplicates after a large mean");
    expectRoundTrip({uint64_t(1) << 62, (uint64_t(1) << 63) - 1, 1, 0, uint64_t(1) << 33}, 1,
                    "escapes of every length");
    std::vector<uint64_t> lengths;
    // Bit b and random bits below it (none for b = 0: a shift by 64 is undefined).
    for (int b = 0; b < 63; ++b)
        lengths.push_back((uint64_t(1) << b) | (b == 0 ? 0 : rng() >> (64 - b)));
    expectRoundTrip(lengths, 7, "one gap of each bit length");
    for (double mean : {0.5, 3.0, 100.0, 1e4, 1e9}) {
        std::geometric_distribution<uint64_t> geometric(1.0 / (1.0 + mean));
        std::vector<uint64_t> gaps(20000);
        for (uint64_t& g : gaps) g = geometric(rng);
        expectRoundTrip(gaps, uint64_t(mean), "geometric");
    }
    // A density that jumps: the parameter must follow it both ways.
    std::vector<uint64_t> jumps;
    for (int block = 0; block < 40; ++block)
        for (int i = 0; i < 50; ++i) jumps.push_back(rng() % (block % 2 ? 1000000 : 3));
    expectRoundTrip(jumps, 10, "jumps");
}

TEST(GapCoder, CostsLittleMoreThanTheEntropyOfGeometricGaps) {
    std::mt19937_64 rng(3);
    for (double mean : {20.0, 1000.0, 50000.0}) {
        const double p = 1.0 / (1.0 + mean);
        std::geometric_distribution<uint64_t> geometric(p);
        std::vector<uint64_t> gaps(100000);
        for (uint64_t& g : gaps) g = geometric(rng);
        const double bits = 8.0 * double(encode(gaps, uint64_t(mean)).size()) / double(gaps.size());
        const double entropy = (-(1 - p) * std::log2(1 - p) - p * std::log2(p)) / p;
        // Rice codes lose under 0.03 bits at the best k; the k of each block
        // of 32 gaps costs 1 to 7 bits, and choosing it from the block
        // itself gains back a little of that.
        EXPECT_LT(bits, entropy + 0.4) << "mean " << mean;
        EXPECT_GT(bits, entropy - 0.05) << "mean " << mean;
    }
}

TEST(GapCoder, DetectsStreamsOfTheWrongLength) {
    std::mt19937_64 rng(4);
    std::vector<uint64_t> gaps(300);
    for (uint64_t& g : gaps) g = rng() % 5000;
    const std::vector<uint8_t> bytes = encode(gaps, 2000);
    bool ended = true;
    // Too short: the reader runs on zero bits and reports it.
    for (size_t cut : {size_t(0), size_t(1), bytes.size() / 2, bytes.size() - 1}) {
        (void)decode(std::span(bytes).first(cut), gaps.size(), 2000, &ended);
        EXPECT_FALSE(ended) << "cut at " << cut;
    }
    // Too long, or fewer gaps asked for than were written.
    std::vector<uint8_t> longer = bytes;
    longer.push_back(0);
    (void)decode(longer, gaps.size(), 2000, &ended);
    EXPECT_FALSE(ended);
    (void)decode(bytes, gaps.size() - 3, 2000, &ended);
    EXPECT_FALSE(ended);
    // A set padding bit after the last code: gaps 1 and 2 take 2 + 3 bits.
    std::vector<uint8_t> padded = encode({1, 2}, 2);
    ASSERT_EQ(padded.size(), 1u);
    (void)decode(padded, 2, 2, &ended);
    EXPECT_TRUE(ended);
    padded.back() |= 0x80;
    (void)decode(padded, 2, 2, &ended);
    EXPECT_FALSE(ended);
}

TEST(GapCoder, ArbitraryBytesAreReadSafely) {
    // Under AddressSanitizer this is the fuzz test of the reader: any bytes,
    // any count, and only the buffer given is touched. The gaps of a stream
    // it accepts are odd sequences the writer must round-trip too.
    std::mt19937_64 rng(9);
    int accepted = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        std::vector<uint8_t> bytes(rng() % 16);
        const uint8_t mask = trial % 3 == 0 ? 0x01 : trial % 3 == 1 ? 0x11 : 0xff;
        for (uint8_t& b : bytes) b = uint8_t(rng() & mask);
        const uint64_t mean = rng() % 3 == 0 ? 0 : rng() % 100000;
        bool ended = false;
        const auto gaps = decode(bytes, rng() % 40, mean, &ended);
        if (!ended) continue;
        ++accepted;
        const std::vector<uint8_t> again = encode(gaps, mean);
        EXPECT_LE(again.size(), bytes.size() + 1) << "trial " << trial;
        EXPECT_EQ(decode(again, gaps.size(), mean, &ended), gaps) << "trial " << trial;
        EXPECT_TRUE(ended);
    }
    EXPECT_GT(accepted, 10);  // the property was exercised
}

TEST(GapCoder, RejectsEscapesTheWriterWouldNotWrite) {
    // k stays 0 (mean 0, code "1"): the gap 5 escaped, with its 3-bit
    // length, is not how the writer codes 5 (five zeros, a one).
    std::vector<uint8_t> bytes(6, 0);
    const uint64_t bits = 1 | uint64_t(3) << 33 | uint64_t(5) << 39;
    for (int b = 0; b < 6; ++b) bytes[size_t(b)] = uint8_t(bits >> (8 * b));
    bool ended = true;
    EXPECT_EQ(decode(bytes, 1, 0, &ended), std::vector<uint64_t>{5});
    EXPECT_FALSE(ended);
    // A k code past kMaxRiceK.
    const std::vector<uint8_t> bigK = {uint8_t(31 << 2), 0x80, 0, 0, 0, 0};
    (void)decode(bigK, 1, 0, &ended);
    EXPECT_FALSE(ended);
}

// The vector block decoder against the scalar one: the same gaps and the
// same verdict on the stream, for streams the writer writes (with escapes,
// k codes of every kind, ends inside and at a block) and for damaged ones.
TEST(GapCoder, WideAndScalarReadersAgree) {
    if (!hasAvx512Vbmi2()) GTEST_SKIP() << "this processor has no AVX-512 VBMI2";
    std::mt19937_64 rng(21);
    const auto agree = [](std::span<const uint8_t> bytes, size_t count, uint64_t mean,
                          const std::string& what) {
        bool wideEnded = false, scalarEnded = false;
        const auto wide = decode(bytes, count, mean, &wideEnded, true);
        const auto scalar = decode(bytes, count, mean, &scalarEnded, false);
        EXPECT_EQ(wide, scalar) << what;
        EXPECT_EQ(wideEnded, scalarEnded) << what;
    };
    for (int trial = 0; trial < 400; ++trial) {
        const double mean = std::exp2(double(rng() % 26));
        std::geometric_distribution<uint64_t> geometric(1.0 / (1.0 + mean));
        std::vector<uint64_t> gaps(rng() % 300);
        for (uint64_t& g : gaps) {
            g = geometric(rng);
            if (rng() % 64 == 0) g <<= rng() % 30;  // some escapes and k jumps
        }
        std::vector<uint8_t> bytes = encode(gaps, uint64_t(mean));
        const std::string what = "trial " + std::to_string(trial);
        agree(bytes, gaps.size(), uint64_t(mean), what);
        if (bytes.empty()) continue;
        agree(std::span(bytes).first(rng() % bytes.size()), gaps.size(), uint64_t(mean),
              what + " truncated");
        bytes[rng() % bytes.size()] ^= uint8_t(1u << (rng() % 8));
        agree(bytes, gaps.size(), uint64_t(mean), what + " with a flipped bit");
        for (uint8_t& b : bytes) b = uint8_t(rng());
        agree(bytes, gaps.size(), uint64_t(mean), what + " random bytes");
    }
}

// Blocks chosen to take every way through the vector decoder, each from
// every bit offset within a byte: unary codes that all end in the block's
// first 64 bits and ones that run into the next 64, and k codes of each
// kind (the same k, one up, one down, a jump).
TEST(GapCoder, WideReaderTakesEveryWayThroughABlock) {
    if (!hasAvx512Vbmi2()) GTEST_SKIP() << "this processor has no AVX-512 VBMI2";
    const auto block = [](std::initializer_list<uint64_t> head, uint64_t rest) {
        std::vector<uint64_t> gaps(head);
        gaps.resize(kGapBlock, rest);
        return gaps;
    };
    const std::vector<std::vector<uint64_t>> kinds = {
        block({}, 0),          // k = 0, 32 unary bits: every end in the first word
        block({20, 20}, 0),    // k = 0, 72 unary bits: ends in the second word
        block({}, 1000),       // a jump to k = 9
        block({}, 2000),       // one up
        block({}, 1000),       // one down
        block({3, 5}, 1000)};  // the same k
    for (uint64_t shift = 0; shift < 8; ++shift)
        for (size_t first = 0; first < kinds.size(); ++first) {
            // The first block's first gap moves every later block by `shift` bits.
            std::vector<uint64_t> gaps = block({shift}, 0);
            for (size_t i = 0; i < kinds.size(); ++i) {
                const auto& kind = kinds[(first + i) % kinds.size()];
                gaps.insert(gaps.end(), kind.begin(), kind.end());
            }
            const std::vector<uint8_t> bytes = encode(gaps, 1);
            const std::string what =
                "shift " + std::to_string(shift) + ", first kind " + std::to_string(first);
            bool wideEnded = false, scalarEnded = false;
            EXPECT_EQ(decode(bytes, gaps.size(), 1, &wideEnded, true), gaps) << what;
            EXPECT_EQ(decode(bytes, gaps.size(), 1, &scalarEnded, false), gaps) << what;
            EXPECT_TRUE(wideEnded) << what;
            EXPECT_TRUE(scalarEnded) << what;
        }
}

}  // namespace
}  // namespace mcvr
