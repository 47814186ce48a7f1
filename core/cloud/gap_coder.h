#pragma once
// The entropy coder of set-coded chunks: the gaps between consecutive sorted
// cell codes as Rice codes (Golomb codes with a power-of-two divisor 2^k),
// with k chosen for each block of 32 gaps. A sorted sample of a density has,
// locally, gaps close to geometric with a mean that follows the density; a
// Rice code with the best k for each short run of gaps is within about a
// tenth of a bit of their entropy, needs no tables, and decodes with one
// count-trailing-zeros and two shifts per gap, with no state carried from
// one gap to the next inside a block.
//
// Bit stream (least significant bit first within each byte, zero bits after
// the last block up to the byte boundary). Gaps come in blocks of kGapBlock
// (the last block holds the rest); a block of m gaps d_i, q_i = d_i >> k:
//   1. its k, 0 <= k <= kMaxRiceK, coded against the previous block's k
//      (the first block's against k0 = riceParameterFor(initialMean)):
//      "1" the same k;  "01" and a bit s: k - 1 (s = 0) or k + 1 (s = 1);
//      "00" and k in 5 bits;
//   2. for each gap, q_i < 32: q_i zero bits and a one bit; otherwise 32
//      zero bits (an escape);
//   3. for each gap, the k low bits of d_i;
//   4. for each escaped gap, L = bit_width(q_i) in 6 bits, then q_i in L bits
//      (its low 32 bits first).
// Keeping the quotients apart from the remainders lets the reader take all
// the unary codes of a 64-bit word with one count-trailing-zeros each and
// the remainders with one shift each, so that no long chain of dependent
// operations runs through every gap. With AVX-512 (VBMI2) a whole block
// decodes without a loop over its gaps: one byte compress gives the ends of
// the unary codes of 64 bits, and one byte permute and shift the remainders
// of 16 gaps (decodeWideBlocks).
//
// The writer takes for each block the k that makes it shortest, counting the
// bits of the k code, among the previous block's k and those from 3 below
// to 2 above the Rice parameter of the block's mean gap (the best k of a
// geometric run is within one of it).

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "core/cloud/cloud_format.h"
#include "core/util/cpu_features.h"

namespace mcvr {

inline constexpr int kGapBlock = 32;
inline constexpr int kMaxRiceK = 24;
inline constexpr int kRiceEscape = 32;

/// The Rice parameter for gaps of mean `mean`: about log2 of it.
inline int riceParameterFor(uint64_t mean) {
    return mean == 0 ? 0 : std::min(int(std::bit_width(mean)) - 1, kMaxRiceK);
}

/// Appends Rice-coded gaps to a byte vector.
class GapWriter {
  public:
    GapWriter(std::vector<uint8_t>& out, uint64_t initialMean)
        : out_(out), k_(riceParameterFor(initialMean)) {}

    void put(uint64_t gap) {
        block_[size_t(pending_++)] = gap;
        if (pending_ == kGapBlock) flushBlock();
    }

    /// Writes the last block and the last partial byte; the writer must
    /// not be used after.
    void finish() {
        if (pending_ > 0) flushBlock();
        if (count_ > 0) out_.push_back(static_cast<uint8_t>(buffer_));
        buffer_ = 0;
        count_ = 0;
    }

  private:
    static int gapBits(uint64_t gap, int k) {
        const uint64_t q = gap >> k;
        return k + (q < kRiceEscape ? int(q) + 1 : kRiceEscape + 6 + int(std::bit_width(q)));
    }

    int kCodeBits(int k) const { return k == k_ ? 1 : (k == k_ - 1 || k == k_ + 1) ? 3 : 7; }

    uint64_t blockBits(int k) const {
        uint64_t total = uint64_t(kCodeBits(k));
        for (int i = 0; i < pending_; ++i) total += uint64_t(gapBits(block_[size_t(i)], k));
        return total;
    }

    void flushBlock() {
        uint64_t sum = 0;
        for (int i = 0; i < pending_; ++i) sum += std::min(block_[size_t(i)], uint64_t(1) << 40);
        const int centre = riceParameterFor(sum / uint64_t(pending_));
        int best = k_;
        uint64_t bestBits = blockBits(k_);
        for (int k = std::max(0, centre - 3); k <= std::min(kMaxRiceK, centre + 2); ++k)
            if (const uint64_t b = blockBits(k); b < bestBits) {
                bestBits = b;
                best = k;
            }
        putK(best);
        const uint64_t mask = (uint64_t(1) << k_) - 1;
        for (int i = 0; i < pending_; ++i) {
            const uint64_t q = block_[size_t(i)] >> k_;
            if (q < kRiceEscape)
                bits(uint64_t(1) << q, int(q) + 1);
            else
                bits(0, kRiceEscape);
        }
        for (int i = 0; i < pending_; ++i) bits(block_[size_t(i)] & mask, k_);
        for (int i = 0; i < pending_; ++i)
            if (const uint64_t q = block_[size_t(i)] >> k_; q >= kRiceEscape) {
                const int length = int(std::bit_width(q));
                bits(uint64_t(length), 6);
                bits(q & 0xffffffffu, std::min(length, 32));
                if (length > 32) bits(q >> 32, length - 32);
            }
        pending_ = 0;
    }

    void putK(int k) {
        if (k == k_) {
            bits(1, 1);
        } else if (k == k_ - 1 || k == k_ + 1) {
            bits(uint64_t(k == k_ + 1) << 2 | 2, 3);
        } else {
            bits(0, 2);
            bits(uint64_t(k), 5);
        }
        k_ = k;
    }

    // The n <= 32 low bits of v; higher bits of v are zero.
    void bits(uint64_t v, int n) {
        buffer_ |= v << count_;
        count_ += n;
        while (count_ >= 8) {
            out_.push_back(static_cast<uint8_t>(buffer_));
            buffer_ >>= 8;
            count_ -= 8;
        }
    }

    std::vector<uint8_t>& out_;
    int k_;
    std::array<uint64_t, kGapBlock> block_{};
    int pending_ = 0;
    uint64_t buffer_ = 0;
    int count_ = 0;
};

/// Decodes up to `blocks` whole blocks of kGapBlock gaps, each with its k
/// code, from bit `bit` of `data` (bits past `size` read as zero; `k` the
/// previous block's k) into `gaps`, as GapReader does; stops before a block
/// with an escaped gap or a k past kMaxRiceK, which the scalar reader then
/// decodes. Returns how many blocks it decoded and leaves `bit` and `k`
/// after the last. Needs hasAvx512Vbmi2().
int decodeWideBlocks(const uint8_t* data, size_t size, uint64_t& bit, int& k, uint64_t* gaps,
                     int blocks);

/// Reads Rice-coded gaps a block at a time. Reading past the end yields
/// zero bits and is reported by finish(), so corrupted input costs time
/// bounded by the number of gaps asked for, never an out-of-bounds read.
class GapReader {
  public:
    /// `wide` (only where hasAvx512Vbmi2()) lets blocks() use
    /// decodeWideBlocks for whole blocks without escapes; both ways give the
    /// same gaps and the same finish().
    GapReader(std::span<const uint8_t> in, uint64_t initialMean, bool wide = hasAvx512Vbmi2())
        : bits_{in.data(), in.size()}, k_(riceParameterFor(initialMean)), wide_(wide) {
        bits_.refill();
    }

    /// Decodes the next `count` gaps into `gaps`: whole blocks, but for a
    /// last partial block when count is not a multiple of kGapBlock.
    void blocks(uint64_t* gaps, int count) {
        for (int done = 0; done < count;) {
            if (wide_ && count - done >= kGapBlock) {
                uint64_t bit = bits_.bitPosition();
                const int n = decodeWideBlocks(bits_.begin, bits_.size, bit, k_, gaps + done,
                                               (count - done) / kGapBlock);
                if (n > 0) {
                    bits_.seek(bit);
                    done += n * kGapBlock;
                    continue;
                }
            }
            const int m = std::min(kGapBlock, count - done);
            block(gaps + done, m);
            done += m;
        }
    }

    /// Decodes the next `count` <= kGapBlock gaps, one block, into `gaps`,
    /// without vector instructions.
    void block(uint64_t* gaps, int count) {
        // A local copy stays in registers: stores to `gaps` cannot alias it.
        Bits b = bits_;
        readK(b);
        const uint32_t escaped = quotients(b, gaps, count);
        remainders(b, gaps, count);
        if (escaped != 0) escapes(b, gaps, escaped);
        bits_ = b;
    }

    /// Whether the codes read so far used exactly the stream's bytes, with
    /// zero bits after the last, and only codes a GapWriter writes: false
    /// for a stream that is truncated, too long or forged.
    bool finish() const {
        if (malformed_) return false;
        const uint64_t used = bits_.bitPosition();
        if (used > 8 * uint64_t(bits_.size) || (used + 7) / 8 != bits_.size) return false;
        const int tail = int(used % 8);
        return tail == 0 || (bits_.begin[bits_.size - 1] >> tail) == 0;
    }

  private:
    struct Bits {
        const uint8_t* begin;
        size_t size;
        size_t position = 0;  // bytes moved into the buffer so far
        uint64_t buffer = 0;
        int available = 0;

        void consume(int n) {
            buffer >>= n;
            available -= n;
        }

        // The stream bit the buffer starts at.
        uint64_t bitPosition() const { return 8 * position - uint64_t(available); }

        // Restarts the buffer at stream bit `bit`.
        void seek(uint64_t bit) {
            position = size_t(bit >> 3);
            buffer = 0;
            available = 0;
            refill();
            consume(int(bit & 7));
        }

        // Keeps at least 56 bits buffered: whole bytes from `position` on.
        // Past the end the missing bytes read as zero. Bits above
        // `available` are already the next bytes', so or-ing them in again
        // changes nothing.
        void refill() {
            if (available > 56) return;
            uint64_t word = 0;
            if (size >= 8 && position <= size - 8) [[likely]] {
                std::memcpy(&word, begin + position, 8);
                if constexpr (!kLittleEndianHost) word = byteSwap(word);
            } else {
                for (size_t b = 0; position + b < size && b < 8; ++b)
                    word |= uint64_t(begin[position + b]) << (8 * b);
            }
            buffer |= word << available;
            const int bytes = (63 - available) >> 3;
            position += size_t(bytes);
            available += 8 * bytes;
        }
    };

    void readK(Bits& b) {
        b.refill();
        if (b.buffer & 1) {
            b.consume(1);
        } else if (b.buffer & 2) {
            k_ += (b.buffer & 4) ? 1 : -1;
            b.consume(3);
        } else {
            k_ = int((b.buffer >> 2) & 31);
            b.consume(7);
        }
        malformed_ |= k_ < 0 || k_ > kMaxRiceK;
        k_ = std::clamp(k_, 0, kMaxRiceK);
    }

    // The unary codes: every one bit in the buffer ends one. Returns the
    // escaped gaps as a bit mask.
    static uint32_t quotients(Bits& b, uint64_t* gaps, int count) {
        uint32_t escaped = 0;
        for (int i = 0; i < count;) {
            b.refill();
            if ((b.buffer & 0xffffffffu) == 0) {
                b.consume(kRiceEscape);
                escaped |= uint32_t(1) << i;
                gaps[i++] = 0;
                continue;
            }
            // Whole codes within the 56 bits a refill guarantees.
            uint64_t ones = b.buffer & ((uint64_t(1) << 56) - 1);
            int used = 0;
            while (ones != 0 && i < count) {
                const int end = std::countr_zero(ones);
                if (end - used >= kRiceEscape) break;  // an escape starts at `used`
                gaps[i++] = uint64_t(end - used);
                used = end + 1;
                ones &= ones - 1;
            }
            b.consume(used);
        }
        return escaped;
    }

    void remainders(Bits& b, uint64_t* gaps, int count) const {
        const int k = k_;
        if (k == 0) return;
        const uint64_t mask = (uint64_t(1) << k) - 1;
        for (int i = 0; i < count;) {
            b.refill();
            // A refill holds at least 56 / k remainders.
            const int start = i, end = std::min(count, i + 56 / k);
            uint64_t buffer = b.buffer;
            for (; i < end; ++i) {
                gaps[i] = gaps[i] << k | (buffer & mask);
                buffer >>= k;
            }
            b.buffer = buffer;
            b.available -= k * (end - start);
        }
    }

    void escapes(Bits& b, uint64_t* gaps, uint32_t escaped) {
        for (; escaped != 0; escaped &= escaped - 1) {
            const int i = std::countr_zero(escaped);
            b.refill();
            const int length = int(b.buffer & 63);
            b.consume(6);
            b.refill();
            const int low = std::min(length, 32);
            uint64_t q = b.buffer & ((uint64_t(1) << low) - 1);
            b.consume(low);
            if (length > 32) {
                b.refill();
                q |= (b.buffer & ((uint64_t(1) << (length - 32)) - 1)) << 32;
                b.consume(length - 32);
            }
            // Only what the writer writes: escapes for long quotients, no
            // leading zeros, and gaps that fit in 64 bits.
            malformed_ |=
                q < uint64_t(kRiceEscape) || int(std::bit_width(q)) != length || length + k_ > 64;
            gaps[i] |= q << k_;
        }
    }

    static uint64_t byteSwap(uint64_t v) {
        uint64_t r = 0;
        for (int b = 0; b < 8; ++b) r |= ((v >> (8 * b)) & 0xff) << (8 * (7 - b));
        return r;
    }

    Bits bits_;
    int k_;
    bool wide_;
    bool malformed_ = false;
};

}  // namespace mcvr
