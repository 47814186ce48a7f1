#pragma once
// Radical inverses for the Halton points (H5, H3, H2) of the paper's Sec. 6.
// Base 2 is a bit reversal; bases 3 and 5 use tables of several digits at a
// time so that a point costs a few multiplications instead of a division per
// digit.

#include <cstdint>

namespace mcvr {

/// H2 of an m-bit index: the bits of k reversed, as an integer in [0, 2^m).
/// It is an involution: reverseBits(reverseBits(k, m), m) == k.
inline uint64_t reverseBits(uint64_t k, int m) {
    k = ((k >> 1) & 0x5555555555555555ull) | ((k & 0x5555555555555555ull) << 1);
    k = ((k >> 2) & 0x3333333333333333ull) | ((k & 0x3333333333333333ull) << 2);
    k = ((k >> 4) & 0x0f0f0f0f0f0f0f0full) | ((k & 0x0f0f0f0f0f0f0f0full) << 4);
    k = ((k >> 8) & 0x00ff00ff00ff00ffull) | ((k & 0x00ff00ff00ff00ffull) << 8);
    k = ((k >> 16) & 0x0000ffff0000ffffull) | ((k & 0x0000ffff0000ffffull) << 16);
    k = (k >> 32) | (k << 32);
    return m == 0 ? 0 : k >> (64 - m);
}

/// Radical inverse of k in base 2, as a double in [0, 1).
inline double radicalInverse2(uint64_t k) {
    return double(reverseBits(k, 64) >> 11) * 0x1.0p-53;
}

/// Radical inverse of k in base 3.
double radicalInverse3(uint64_t k);
/// Radical inverse of k in base 5.
double radicalInverse5(uint64_t k);
/// The digit table behind radicalInverse3 or radicalInverse5, for their
/// vector forms: values[i] is the radical inverse of i for i < size, and
/// each further block of digits (k / size, k / size^2, ...) adds its entry
/// scaled by 1 / size once more, summed from the lowest block up.
struct DigitTableView {
    const double* values = nullptr;
    uint64_t size = 0;
};
DigitTableView radicalInverse3Table();
DigitTableView radicalInverse5Table();

/// Reference implementation, one digit at a time, for any base >= 2.
double radicalInverse(uint64_t k, uint64_t base);

}  // namespace mcvr
